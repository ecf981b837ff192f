#!/usr/bin/env node
// Blending reference: three.js's AnimationMixer blends clips of a glTF the way a three.js
// application does, and prints every node's world matrix.
//
// Usage: node tools/reference/blend_pose.mjs FILE.glb SPEC.json
//   SPEC: {"frames": [{"layers": [{"clip": INDEX, "time": SECONDS, "weight": W,
//                                   "mask": [NODE NAMES] (optional), "additive": true|false}]}]}
// Prints a JSON array, one entry per frame: {"nodes": [{"name", "parent", "world": [16]}]}.
//
// Who computes what (three.js 0.187, see package.json):
//   * GLTFLoader reads the file (through lib/reference.mjs, which strips materials and images).
//   * A mask keeps only the tracks of the named nodes (a new AnimationClip of those tracks), as
//     three.js applications mask a layer.
//   * An additive layer is AnimationUtils.makeClipAdditive(clip) against the clip's own first
//     frame, played with AdditiveAnimationBlendMode.
//   * Each layer is an AnimationAction played in layer order (the mixer accumulates in that
//     order) with setEffectiveWeight(W) and its own time; mixer.update(0) applies them
//     (PropertyMixer: running slerp/lerp of normal actions, the original value completing a
//     total weight under 1, then the additive ones).
//   * Object3D.updateMatrixWorld gives the world matrices.
import fs from 'node:fs';
import * as THREE from 'three';
import { loadAsset } from './lib/reference.mjs';

const [file, specFile] = process.argv.slice(2);
if (!file || !specFile) {
  process.stderr.write('usage: node blend_pose.mjs FILE.glb SPEC.json\n');
  process.exit(2);
}
const spec = JSON.parse(fs.readFileSync(specFile, 'utf8'));
const asset = await loadAsset(file);
const scene = asset.gltf.scenes[0];
const mixer = asset.mixers[0];

function layerClip(layer) {
  let clip = asset.gltf.animations[layer.clip];
  if (!clip) throw new Error(`no animation ${layer.clip}`);
  if (layer.mask) {
    const keep = new Set(layer.mask);
    const tracks = clip.tracks.filter((t) => {
      const node = THREE.PropertyBinding.parseTrackName(t.name).nodeName;
      const obj = THREE.PropertyBinding.findNode(scene, node);
      return obj && keep.has(obj.name);
    });
    clip = new THREE.AnimationClip(`${clip.name}-masked-${[...keep].join(',')}`, clip.duration, tracks);
  }
  if (layer.additive) {
    clip = THREE.AnimationUtils.makeClipAdditive(clip.clone(), 0, asset.gltf.animations[layer.clip]);
    clip.name = `${clip.name}-additive`;
    clip.blendMode = THREE.AdditiveAnimationBlendMode;
  }
  return clip;
}

const out = [];
for (const frame of spec.frames) {
  mixer.stopAllAction();
  mixer.uncacheRoot(scene);
  const actions = frame.layers.map((layer) => {
    const clip = layerClip(layer);
    const action = mixer.clipAction(clip, scene, layer.additive ? THREE.AdditiveAnimationBlendMode : THREE.NormalAnimationBlendMode);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.setEffectiveWeight(layer.weight);
    action.play();
    action.time = layer.time;
    return action;
  });
  mixer.update(0);
  scene.updateMatrixWorld(true);
  out.push({
    nodes: asset.nodeObjects.map((o, i) => ({
      name: asset.json.nodes[i].name ?? null,
      parent: asset.parents[i],
      world: Array.from(o.matrixWorld.elements),
    })),
  });
  for (const a of actions) a.stop();
}
process.stdout.write(JSON.stringify(out) + '\n');
