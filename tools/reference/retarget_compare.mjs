#!/usr/bin/env node
// Retargeting side by side: three.js SkeletonUtils.retargetClip against animkit's output, from
// a BVH onto a BVH skeleton or a glTF character, both judged by one measure computed here.
//
// Usage: node tools/reference/retarget_compare.mjs SOURCE.bvh TARGET.(bvh|glb) ANIMKIT_OUT.(bvh|glb) MAP.json
//        [--scale S] [--stride K]
//   MAP.json: {"pairs": [{"source": NAME, "target": NAME}, ...], "hip": SOURCE_HIPS} — the pairs
//   `animkit retarget --json` printed (the same map is given to three.js as options.names).
//   --scale: the hip position factor (three.js options.scale; animkit's "scale").
// Prints {"frames", "bones", "three": {median_deg, p95_deg, max_deg}, "animkit": {...},
// "frame_shift": {"three", "animkit"}, "three_retarget_frames_per_second"} (retargetClip's own
// time, for docs/PERFORMANCE.md; the test does not judge it).
//
// Who computes what:
//   * three.js BVHLoader (through lib/bvh_reference.mjs, with its corrections) reads the BVH
//     files, GLTFLoader (through lib/reference.mjs) the glTF ones; three.js
//     SkeletonUtils.retargetClip (with AnimationMixer on the source) makes three.js's clip onto
//     the target's SkinnedMesh, with the map as options.names, the source hips as options.hip.
//   * THIS FILE: poses each result frame by frame (three.js's clip by key index on the target's
//     bones, in the target's scene; animkit's BVH through poseFrame, its glTF's new clip — the
//     file's last — through three.js's AnimationMixer at its key times), and measures, for every mapped target joint and each next mapped
//     joint down its branches, the angle in world space between the source's bone and the
//     target's (bones shorter than 1e-6 of the skeleton at rest left out, as animkit does).
//   * frame_shift: the shift s in −2..2 for which target frame f + s best matches source frame
//     f (mean angle): 0 means no shift.
import fs from 'node:fs';
import * as THREE from 'three';
import { retargetClip } from 'three/addons/utils/SkeletonUtils.js';
import { loadBvh } from './lib/bvh_reference.mjs';
import { applyClip, loadAsset } from './lib/reference.mjs';

const args = process.argv.slice(2);
if (args.length < 4) {
  process.stderr.write('usage: node retarget_compare.mjs SOURCE.bvh TARGET.bvh ANIMKIT_OUT.bvh MAP.json [--scale S] [--stride K]\n');
  process.exit(2);
}
const [srcFile, tgtFile, oursFile, mapFile] = args;
let scale = 1, stride = 1;
for (let i = 4; i < args.length; i++) {
  if (args[i] === '--scale') scale = Number(args[++i]);
  else if (args[i] === '--stride') stride = Number(args[++i]);
}
const map = JSON.parse(fs.readFileSync(mapFile, 'utf8'));

const src = loadBvh(srcFile);
const names = {};
for (const p of map.pairs) names[p.target] = p.source;
const clip = src.correctedClip();
let threeSeconds = 0;
// three.js's retargetClip onto a SkinnedMesh, timed.
function threeRetarget(mesh) {
  const started = performance.now();
  const result = retargetClip(mesh, src.skeleton, clip, { names, hip: map.hip, scale });
  threeSeconds = (performance.now() - started) / 1000;
  return result;
}
// Tracks of three.js's clip, bound to the target's bones by name; posed at key k.
function boundTracks(threeClip, bones) {
  // (End Sites are all "ENDSITE" in BVHLoader: retargetClip writes a track for them by that
  // name, which stays at rest here, as End Sites have no motion.)
  return threeClip.tracks.map((t) => {
    const m = /^\.bones\[(.*)\]\.(position|quaternion)$/.exec(t.name);
    return { bone: m[1] === 'ENDSITE' ? null : bones.find((b) => b.name === m[1]), kind: m[2], values: t.values };
  }).filter((t) => t.bone);
}
function applyKey(tracks, k) {
  for (const t of tracks) {
    if (t.kind === 'position') t.bone.position.fromArray(t.values, 3 * k);
    else t.bone.quaternion.fromArray(t.values, 4 * k);
  }
}
const positionsOf = (posed) => posed.map((n) => new THREE.Vector3(n.world[12], n.world[13], n.world[14]));

// The target, either a BVH skeleton or a glTF character: its nodes ({name, parent}), node
// positions at rest, three.js's result posed at key k and animkit's at frame f (world
// positions per node).
async function bvhTarget() {
  const tgt = loadBvh(tgtFile), ours = loadBvh(oursFile);
  // three.js: the target as an object with a skeleton (a SkinnedMesh without triangles).
  const mesh = new THREE.SkinnedMesh(new THREE.BufferGeometry(), new THREE.MeshBasicMaterial());
  mesh.add(tgt.bones[0]);
  mesh.bind(tgt.skeleton);
  const threeClip = threeRetarget(mesh);
  const restPose = tgt.bones.map((b) => ({ p: b.position.clone(), q: b.quaternion.clone() }));
  const tracks = boundTracks(threeClip, tgt.bones);
  const atRest = () => tgt.bones.forEach((b, i) => { b.position.copy(restPose[i].p); b.quaternion.copy(restPose[i].q); b.scale.set(1, 1, 1); });
  const worldPositions = () => {
    mesh.updateMatrixWorld(true);  // world relative to the mesh (its own transform is the identity)
    return tgt.bones.map((b) => new THREE.Vector3().setFromMatrixPosition(b.matrixWorld));
  };
  return {
    nodes: tgt.nodes, threeKeys: threeClip.tracks[0].times.length, ourFrames: ours.frameCount,
    rest: () => { atRest(); return worldPositions(); },
    three: (k) => { atRest(); applyKey(tracks, k); return worldPositions(); },
    ours: (f) => positionsOf(ours.poseFrame(f)),
  };
}
async function gltfTarget() {
  const tgt = await loadAsset(tgtFile), ours = await loadAsset(oursFile);
  let mesh = null;
  tgt.gltf.scene.traverse((o) => { if (!mesh && o.isSkinnedMesh) mesh = o; });
  if (!mesh) throw new Error(`${tgtFile}: no skinned mesh`);
  const objects = tgt.nodeObjects;
  const restPose = objects.map((o) => ({ p: o.position.clone(), q: o.quaternion.clone(), s: o.scale.clone() }));
  const atRest = () => objects.forEach((o, i) => { o.position.copy(restPose[i].p); o.quaternion.copy(restPose[i].q); o.scale.copy(restPose[i].s); });
  const worldPositions = () => {
    tgt.gltf.scene.updateMatrixWorld(true);
    return objects.map((o) => new THREE.Vector3().setFromMatrixPosition(o.matrixWorld));
  };
  atRest();
  tgt.gltf.scene.updateMatrixWorld(true);
  const threeClip = threeRetarget(mesh);
  const tracks = boundTracks(threeClip, mesh.skeleton.bones);
  // animkit's clip is the output's last; one key per source frame.
  const clipIndex = ours.gltf.animations.length - 1;
  const times = ours.gltf.animations[clipIndex].tracks[0].times;
  const nodes = tgt.json.nodes.map((n, k) => ({ name: n.name, parent: tgt.parents[k] }));
  return {
    nodes, threeKeys: threeClip.tracks[0].times.length, ourFrames: times.length,
    rest: () => { atRest(); return worldPositions(); },
    three: (k) => { atRest(); applyKey(tracks, k); return worldPositions(); },
    ours: (f) => {
      applyClip(ours, clipIndex, times[f]);
      ours.gltf.scene.updateMatrixWorld(true);
      return ours.nodeObjects.map((o) => new THREE.Vector3().setFromMatrixPosition(o.matrixWorld));
    },
  };
}
const target = /\.(glb|gltf|vrm)$/i.test(tgtFile) ? await gltfTarget() : await bvhTarget();
const tgtIndex = new Map(target.nodes.map((n, k) => [n.name, k]));

// The bones measured: mapped target joints and the next mapped joints down each branch.
const srcIndex = new Map(src.nodes.map((n, k) => [n.name, k]));
const pairOfTarget = new Map();
map.pairs.forEach((p, i) => pairOfTarget.set(tgtIndex.get(p.target), i));
const bones = [];
target.nodes.forEach((n, k) => {
  if (!pairOfTarget.has(k)) return;
  let a = n.parent;
  while (a >= 0 && !pairOfTarget.has(a)) a = target.nodes[a].parent;
  if (a < 0) return;
  const parent = map.pairs[pairOfTarget.get(a)], child = map.pairs[pairOfTarget.get(k)];
  bones.push({ s0: srcIndex.get(parent.source), s1: srcIndex.get(child.source), t0: a, t1: k });
});
function size(points) {
  const box = new THREE.Box3().setFromPoints(points);
  return box.getSize(new THREE.Vector3()).length();
}
// Rest lengths from the skeletons at rest (every rotation identity, offsets as in the files).
const restLen = (positions, a, b) => positions[a].distanceTo(positions[b]);
const tgtRestPositions = target.rest();
const srcRestPositions = (() => {
  src.bones.forEach((b) => b.quaternion.identity());
  src.bones[0].updateMatrixWorld(true);
  return src.bones.map((b) => new THREE.Vector3().setFromMatrixPosition(b.matrixWorld));
})();
const sEps = 1e-6 * size(srcRestPositions), tEps = 1e-6 * size(tgtRestPositions);
const measured = bones.filter((b) => restLen(srcRestPositions, b.s0, b.s1) > sEps && restLen(tgtRestPositions, b.t0, b.t1) > tEps);

const frames = src.frameCount;
const srcPoses = [], threePoses = [], ourPoses = [];
for (let f = 0; f < frames; f += stride) {
  srcPoses.push(positionsOf(src.poseFrame(f)));
  threePoses.push(target.three(Math.min(f, target.threeKeys - 1)));
  ourPoses.push(target.ours(Math.min(f, target.ourFrames - 1)));
}
function angle(sp, tp, b) {
  const ds = sp[b.s1].clone().sub(sp[b.s0]), dt = tp[b.t1].clone().sub(tp[b.t0]);
  return ds.length() > 0 && dt.length() > 0 ? ds.angleTo(dt) * 180 / Math.PI : 0;
}
function stats(targetPoses) {
  const all = [];
  for (let i = 0; i < srcPoses.length; i++) for (const b of measured) all.push(angle(srcPoses[i], targetPoses[i], b));
  all.sort((x, y) => x - y);
  return { median_deg: all[Math.floor(all.length / 2)], p95_deg: all[Math.floor(all.length * 0.95)], max_deg: all[all.length - 1] };
}
function shift(targetPoses) {
  let best = 0, bestErr = Infinity;
  for (let s = -2; s <= 2; s++) {
    let sum = 0, n = 0;
    for (let i = 2; i + 2 < srcPoses.length; i++) for (const b of measured) { sum += angle(srcPoses[i], targetPoses[i + s], b); n++; }
    if (sum / n < bestErr) { bestErr = sum / n; best = s; }
  }
  return best;
}
process.stdout.write(JSON.stringify({
  frames: srcPoses.length, bones: measured.length,
  three: stats(threePoses), animkit: stats(ourPoses),
  frame_shift: stride === 1 ? { three: shift(threePoses), animkit: shift(ourPoses) } : null,
  three_retarget_frames_per_second: src.frameCount / threeSeconds,
}) + '\n');
