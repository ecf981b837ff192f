#!/usr/bin/env node
// Spring-bone and node-constraint reference: @pixiv/three-vrm-springbone and
// @pixiv/three-vrm-node-constraint 3.5.5 (the VRM consortium's reference implementations of
// VRMC_springBone 1.0 and VRMC_node_constraint 1.0, on three.js 0.187) evaluate a glTF's
// constraints and simulate its springs while one of its clips drives the body, and print the
// world matrices of every spring and constrained node per frame.
//
// Usage: node tools/reference/springbone_sim.mjs FILE.glb SPEC.json
//   SPEC: {"clip": INDEX or null (the rest pose), "fps": 60, "frames": N}
//   Frame f is the clip (looped over its keys' range) at start + f/fps; the chains are reset at
//   frame 0 and stepped by 1/fps
//   at every frame, the first included (animkit's bake_springs does the same).
// Prints {"nodes": [spring node indices], "frames": [[16 numbers per node, column-major], ...]}.
//
// Who computes what:
//   * GLTFLoader (through lib/reference.mjs) reads the file; AnimationMixer plays the clip.
//   * THIS FILE reads extensions.VRMC_springBone from the JSON and builds three-vrm's objects
//     from it as three-vrm's VRMSpringBoneLoaderPlugin does (a VRMSpringBoneJoint per pair of
//     consecutive joints with the first's parameters, colliders added as children of their
//     nodes, the spring's collider groups and center), with the specification's defaults where
//     the file leaves a parameter out (animkit writes every one).
//   * three-vrm's VRMSpringBoneManager does the simulation (setInitState at rest, reset at
//     frame 0, update(1/fps) each frame).
//   * SPEC CORRECTION: three-vrm 3.5.5 measures a bone's length from its child's world matrix
//     as the previous frame left it, so a moving character's bones are off by a frame's
//     travel; the specification's length is the bone's own. Before each joint's update the
//     child's world matrix is brought up to date (its parent is the bone, just posed).
import fs from 'node:fs';
import * as THREE from 'three';
import {
  VRMSpringBoneCollider, VRMSpringBoneColliderShapeCapsule, VRMSpringBoneColliderShapeSphere,
  VRMSpringBoneJoint, VRMSpringBoneManager,
} from '@pixiv/three-vrm-springbone';
import {
  VRMAimConstraint, VRMNodeConstraintManager, VRMRollConstraint, VRMRotationConstraint,
} from '@pixiv/three-vrm-node-constraint';
import { applyClip, loadAsset } from './lib/reference.mjs';

const [file, specFile] = process.argv.slice(2);
if (!file || !specFile) {
  process.stderr.write('usage: node springbone_sim.mjs FILE.glb SPEC.json\n');
  process.exit(2);
}
const spec = JSON.parse(fs.readFileSync(specFile, 'utf8'));
const asset = await loadAsset(file);
const scene = asset.gltf.scenes[0];
const ext = asset.json.extensions?.VRMC_springBone || { springs: [] };

const update = VRMSpringBoneJoint.prototype.update;
VRMSpringBoneJoint.prototype.update = function (delta) {  // SPEC CORRECTION (above)
  if (this.child) {
    this.child.updateMatrix();
    this.child.matrixWorld.multiplyMatrices(this.child.parent.matrixWorld, this.child.matrix);
  }
  return update.call(this, delta);
};

const node = (i) => asset.nodeObjects[i];
const vec = (a, d) => (a ? new THREE.Vector3().fromArray(a) : d.clone());
applyClip(asset, null, 0);
scene.updateMatrixWorld(true);
const colliders = (ext.colliders || []).map((c) => {
  const s = c.shape.sphere, k = c.shape.capsule;
  const shape = s
    ? new VRMSpringBoneColliderShapeSphere({ offset: vec(s.offset, new THREE.Vector3()), radius: s.radius ?? 0 })
    : new VRMSpringBoneColliderShapeCapsule({ offset: vec(k.offset, new THREE.Vector3()), tail: vec(k.tail, new THREE.Vector3()), radius: k.radius ?? 0 });
  const collider = new VRMSpringBoneCollider(shape);
  node(c.node).add(collider);
  return collider;
});
const groups = (ext.colliderGroups || []).map((g) => ({ colliders: g.colliders.map((i) => colliders[i]), name: g.name }));
scene.updateMatrixWorld(true);
const manager = new VRMSpringBoneManager();
const springNodes = new Set();
for (const s of ext.springs || []) {
  const springGroups = (s.colliderGroups || []).map((i) => groups[i]);
  for (const j of s.joints) springNodes.add(j.node);
  for (let k = 1; k < s.joints.length; k++) {
    const j = s.joints[k - 1];
    const joint = new VRMSpringBoneJoint(node(j.node), node(s.joints[k].node), {
      hitRadius: j.hitRadius ?? 0, stiffness: j.stiffness ?? 1, gravityPower: j.gravityPower ?? 0,
      gravityDir: vec(j.gravityDir, new THREE.Vector3(0, -1, 0)), dragForce: j.dragForce ?? 0.5,
    }, springGroups);
    if (s.center !== undefined) joint.center = node(s.center);
    manager.addJoint(joint);
  }
}
scene.updateMatrixWorld(true);
manager.setInitState();
// Node constraints (VRMC_node_constraint on nodes), as three-vrm's VRMNodeConstraintLoaderPlugin
// makes them: evaluated each frame after the clip and before the springs, as VRM.update does.
const constraints = new VRMNodeConstraintManager();
const constrainedNodes = [];
asset.json.nodes.forEach((n, i) => {
  const c = n.extensions?.VRMC_node_constraint?.constraint;
  if (!c) return;
  let k;
  if (c.roll) {
    k = new VRMRollConstraint(node(i), node(c.roll.source));
    k.rollAxis = c.roll.rollAxis;
    k.weight = c.roll.weight ?? 1;
  } else if (c.aim) {
    k = new VRMAimConstraint(node(i), node(c.aim.source));
    k.aimAxis = c.aim.aimAxis;
    k.weight = c.aim.weight ?? 1;
  } else {
    k = new VRMRotationConstraint(node(i), node(c.rotation.source));
    k.weight = c.rotation.weight ?? 1;
  }
  constraints.addConstraint(k);
  constrainedNodes.push(i);
});
scene.updateMatrixWorld(true);
constraints.setInitState();

const clip = spec.clip === null || spec.clip === undefined ? null : spec.clip;
const start = clip === null ? 0 : Math.min(...asset.gltf.animations[clip].tracks.map((t) => t.times[0]));
const end = clip === null ? 0 : Math.max(...asset.gltf.animations[clip].tracks.map((t) => t.times[t.times.length - 1]));
// The clip loops over its keys' range [start, end] (animkit's Extrapolation::Loop; three.js's
// LoopRepeat would loop over [0, end], which differs for a clip whose first key is after 0):
// the looped time is computed here (in float, as animkit does) and played clamped.
function looped(t) {
  const f = Math.fround, d = f(f(end) - f(start));
  if (!(d > 0)) return start;
  let u = f(f(t) - f(start)) % d;
  if (u < 0) u = f(u + d);
  if (u === 0 && t > start) u = d;
  return f(f(start) + f(u));
}
const nodes = [...new Set([...springNodes, ...constrainedNodes])].sort((a, b) => a - b);
const frames = [];
for (let f = 0; f < spec.frames; f++) {
  const t = start + f / spec.fps;
  if (clip === null) applyClip(asset, null, 0);
  else {
    const mixer = asset.mixers[0];
    mixer.stopAllAction();
    const action = mixer.clipAction(asset.gltf.animations[clip]);
    action.reset();
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    mixer.setTime(looped(t));
  }
  scene.updateMatrixWorld(true);
  constraints.update();
  scene.updateMatrixWorld(true);
  if (f === 0) manager.reset();
  manager.update(1 / spec.fps);
  frames.push(nodes.map((i) => Array.from(node(i).matrixWorld.elements)));
}
process.stdout.write(JSON.stringify({ nodes, frames }) + '\n');
