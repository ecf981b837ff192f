#!/usr/bin/env node
// three-vrm's spring-bone step on the scene of bench/procedural_bench.cpp (chains of 10 bones
// hanging from one moving body, 8 colliders — 4 spheres, 4 capsules — that every chain collides
// with), for docs/PERFORMANCE.md beside animkit's BM_SpringBoneStep.
//
// Usage: node tools/reference/springbone_bench.mjs JOINTS [FRAMES]
// Prints {"joints", "frames", "ns_per_joint"} (VRMSpringBoneManager.update alone, timed over
// FRAMES frames after as many to warm up).
import * as THREE from 'three';
import {
  VRMSpringBoneCollider, VRMSpringBoneColliderShapeCapsule, VRMSpringBoneColliderShapeSphere,
  VRMSpringBoneJoint, VRMSpringBoneManager,
} from '@pixiv/three-vrm-springbone';

const joints = Number(process.argv[2] || 1000), frames = Number(process.argv[3] || 200);
const chains = Math.floor(joints / 10);
const root = new THREE.Group();
const body = new THREE.Object3D();
body.position.set(0, 1.5, 0);
root.add(body);
const colliders = [];
for (let k = 0; k < 8; k++) {
  const offset = new THREE.Vector3(Math.cos(k * 0.8) * 0.3, -0.2 - 0.05 * k, Math.sin(k * 0.8) * 0.3);
  const tail = offset.clone().add(new THREE.Vector3(0, -0.2, 0.1));
  const shape = k % 2
    ? new VRMSpringBoneColliderShapeCapsule({ offset, tail, radius: 0.08 })
    : new VRMSpringBoneColliderShapeSphere({ offset, radius: 0.08 });
  const c = new VRMSpringBoneCollider(shape);
  body.add(c);
  colliders.push(c);
}
const group = { colliders };
const side = Math.ceil(Math.sqrt(chains));
const chainNodes = [];
for (let c = 0; c < chains; c++) {
  let parent = body;
  const nodes = [];
  for (let k = 0; k <= 10; k++) {
    const n = new THREE.Object3D();
    if (k === 0) n.position.set((0.4 * (c % side)) / side - 0.2, 0, (0.4 * Math.floor(c / side)) / side - 0.2);
    else n.position.set(0, -0.05, 0);
    parent.add(n);
    nodes.push(n);
    parent = n;
  }
  chainNodes.push(nodes);
}
root.updateMatrixWorld(true);
const manager = new VRMSpringBoneManager();
for (const nodes of chainNodes)
  for (let k = 0; k < 10; k++)
    manager.addJoint(new VRMSpringBoneJoint(nodes[k], nodes[k + 1],
      { stiffness: 0.8, dragForce: 0.4, gravityPower: 0.5, hitRadius: 0.01 }, [group]));
root.updateMatrixWorld(true);
manager.setInitState();
let t = 0;
const dt = 1 / 60;
function frame() {
  t += dt;
  body.position.set(0.3 * Math.sin(3 * t), 1.5 + 0.1 * Math.sin(5 * t), 0.2 * Math.cos(2 * t));
  body.updateMatrix();
  manager.update(dt);
}
for (let f = 0; f < frames; f++) frame();
let spent = 0;
for (let f = 0; f < frames; f++) {
  const started = process.hrtime.bigint();
  frame();
  spent += Number(process.hrtime.bigint() - started);
}
process.stdout.write(JSON.stringify({ joints: chains * 10, frames, ns_per_joint: spent / frames / (chains * 10) }) + '\n');
