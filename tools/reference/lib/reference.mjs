// Reference poser for glTF 2.0 assets, built on three.js (GLTFLoader + AnimationMixer).
//
// Who computes what:
//   * three.js GLTFLoader  : parses the glTF JSON/GLB, decodes accessors (incl. sparse and
//                            normalized ones), builds the node hierarchy, skins
//                            (Skeleton.bones / boneInverses), morph targets, animation clips.
//   * three.js AnimationMixer / interpolants : samples every channel at time t
//                            (LINEAR, slerp for rotations, STEP, and GLTFLoader's
//                            GLTFCubicSplineInterpolant for CUBICSPLINE).
//   * three.js Object3D.updateMatrixWorld : local TRS -> world matrices.
//   * three.js Mesh.getVertexPosition     : base position + sum(w_i * target_i) (morphing).
//   * THIS FILE (plain code, glTF 2.0 spec §3.7.3 "Skins"):
//                            skinned position = sum_k w_k * (world(joint_k) * IBM_k) * p,
//                            using three.js's bone world matrices and inverse bind matrices.
//                            three.js's own skinning result (SkinnedMesh.getVertexPosition)
//                            is computed too, as a cross-check (see `diag`).
//   * THIS FILE: reading the container (GLB / .gltf + .bin / data URIs) into one GLB in
//                memory, stripping textures/materials (Node has no image decoder), and the
//                --loop time wrap.
//
// Semantic corrections applied to three.js (each one marked "SPEC CORRECTION" below):
//   1. GLTFLoader calls SkinnedMesh.normalizeSkinWeights() on every skinned primitive
//      ("fix malformed assets", three.js #15319). The spec formula uses WEIGHTS_n as stored,
//      so the renormalisation is disabled.
//   2. Skinned vertex world position: three.js renders
//         matrixWorld(mesh) * bindMatrixInverse * sum_k w_k * bone_k.matrixWorld * boneInverse_k * bindMatrix * p
//      GLTFLoader binds with bindMatrix = identity and bindMode 'attached' (bindMatrixInverse is
//      re-set to inverse(matrixWorld(mesh)) on every updateMatrixWorld), so the mesh node's
//      transform cancels and this equals the spec formula. We do not rely on that: the output
//      is computed directly with the spec formula (the mesh node's own transform is NOT
//      applied), and three.js's own path is only compared against it.
//   3. Non-unit quaternions (node.rotation and rotation sampler outputs) are normalised before
//      use (three.js composes matrices assuming |q| = 1, so a non-unit q would add a scale of
//      |q|^2). glTF requires unit quaternions; several Khronos samples use 0.707 literals.
//      Disable with { normalizeRotations: false } / --raw-rotations.
//   4. Time: the action is LoopOnce + clampWhenFinished and is reset before every sample, so
//      t < first key -> first key, t > last key -> last key (per channel, by the interpolant).
//      --loop wrapping is done here, not by three.js's LoopRepeat.

import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

// ---------------------------------------------------------------------------------------------
// SPEC CORRECTION 1: keep skin weights exactly as stored in the file.
// (GLTFLoader.loadMesh calls mesh.normalizeSkinWeights() for every SkinnedMesh.)
THREE.SkinnedMesh.prototype.normalizeSkinWeights = function () { /* disabled on purpose */ };

// ---------------------------------------------------------------------------------------------
// Container handling: produce { json, bin } with all buffers merged into one binary blob.

const GLB_MAGIC = 0x46546c67; // 'glTF'
const CHUNK_JSON = 0x4e4f534a;
const CHUNK_BIN = 0x004e4942;

export function readContainer(file) {
  const bytes = fs.readFileSync(file);
  const dir = path.dirname(file);
  let json;
  let glbBin = null;
  if (bytes.length >= 12 && bytes.readUInt32LE(0) === GLB_MAGIC) {
    const total = bytes.readUInt32LE(8);
    let off = 12;
    while (off + 8 <= total) {
      const len = bytes.readUInt32LE(off);
      const type = bytes.readUInt32LE(off + 4);
      const data = bytes.subarray(off + 8, off + 8 + len);
      if (type === CHUNK_JSON) json = JSON.parse(new TextDecoder().decode(data));
      else if (type === CHUNK_BIN && glbBin === null) glbBin = data;
      off += 8 + len;
    }
    if (!json) throw new Error('GLB without JSON chunk');
  } else {
    json = JSON.parse(bytes.toString('utf8'));
  }
  const buffers = (json.buffers || []).map((b, i) => {
    if (b.uri === undefined) {
      if (i !== 0 || glbBin === null) throw new Error(`buffer ${i} has no uri and there is no GLB BIN chunk`);
      return glbBin;
    }
    const m = /^data:[^,]*?(;base64)?,(.*)$/s.exec(b.uri);
    if (m) return m[1] ? Buffer.from(m[2], 'base64') : Buffer.from(decodeURIComponent(m[2]), 'latin1');
    return fs.readFileSync(path.join(dir, decodeURIComponent(b.uri)));
  });
  return { json, buffers };
}

const TEXTURE_OR_MATERIAL_EXT = /^(KHR_texture_|KHR_materials_|EXT_texture_|MSFT_texture_)/;

// Strip everything image/material related: positions and transforms do not depend on it, and
// Node.js cannot decode images (three.js would need a DOM / createImageBitmap).
function stripMaterials(json) {
  delete json.images;
  delete json.textures;
  delete json.samplers;
  delete json.materials;
  for (const mesh of json.meshes || []) {
    for (const prim of mesh.primitives || []) {
      delete prim.material;
      if (prim.extensions) delete prim.extensions.KHR_materials_variants;
    }
  }
  if (json.extensions) delete json.extensions.KHR_materials_variants;
  for (const key of ['extensionsUsed', 'extensionsRequired']) {
    if (json[key]) json[key] = json[key].filter((e) => !TEXTURE_OR_MATERIAL_EXT.test(e));
  }
  const unsupported = (json.extensionsRequired || []).filter(
    (e) => !['KHR_mesh_quantization', 'KHR_lights_punctual', 'KHR_materials_emissive_strength'].includes(e));
  if (unsupported.length) throw new Error('unsupported required extensions: ' + unsupported.join(', '));
}

// Merge all buffers into buffer 0 and build an in-memory GLB (so GLTFLoader never does I/O).
function toGlb(json, buffers) {
  const bases = [];
  let total = 0;
  for (const b of buffers) {
    total = Math.ceil(total / 16) * 16; // keep every buffer 16-byte aligned
    bases.push(total);
    total += b.length;
  }
  const bin = Buffer.alloc(Math.ceil(total / 4) * 4);
  buffers.forEach((b, i) => b.copy ? b.copy(bin, bases[i]) : bin.set(b, bases[i]));
  for (const bv of json.bufferViews || []) {
    bv.byteOffset = (bv.byteOffset || 0) + bases[bv.buffer];
    bv.buffer = 0;
  }
  json.buffers = buffers.length ? [{ byteLength: bin.length }] : undefined;
  if (!json.buffers) delete json.buffers;
  let jsonBytes = Buffer.from(JSON.stringify(json), 'utf8');
  const pad = (4 - (jsonBytes.length % 4)) % 4;
  jsonBytes = Buffer.concat([jsonBytes, Buffer.alloc(pad, 0x20)]);
  const hasBin = bin.length > 0;
  const length = 12 + 8 + jsonBytes.length + (hasBin ? 8 + bin.length : 0);
  const out = Buffer.alloc(length);
  out.writeUInt32LE(GLB_MAGIC, 0);
  out.writeUInt32LE(2, 4);
  out.writeUInt32LE(length, 8);
  out.writeUInt32LE(jsonBytes.length, 12);
  out.writeUInt32LE(CHUNK_JSON, 16);
  jsonBytes.copy(out, 20);
  if (hasBin) {
    const o = 20 + jsonBytes.length;
    out.writeUInt32LE(bin.length, o);
    out.writeUInt32LE(CHUNK_BIN, o + 4);
    bin.copy(out, o + 8);
  }
  return out.buffer.slice(out.byteOffset, out.byteOffset + out.length);
}

function normalizeQuat(a, o) {
  const l = Math.hypot(a[o], a[o + 1], a[o + 2], a[o + 3]);
  if (l > 0) for (let i = 0; i < 4; i++) a[o + i] /= l;
}

// ---------------------------------------------------------------------------------------------

export async function loadAsset(file, { normalizeRotations = true } = {}) {
  const { json, buffers } = readContainer(file);
  const original = JSON.parse(JSON.stringify(json)); // untouched copy (names, hierarchy)
  stripMaterials(json);
  for (const p of json.meshes?.flatMap((m) => m.primitives) || []) {
    if (p.attributes && (p.attributes.JOINTS_1 !== undefined || p.attributes.WEIGHTS_1 !== undefined)) {
      // three.js only reads JOINTS_0/WEIGHTS_0; refuse rather than print a wrong reference.
      throw new Error('more than 4 joint influences (JOINTS_1/WEIGHTS_1) are not supported by this reference');
    }
  }
  if (normalizeRotations) {
    // SPEC CORRECTION 3 (static part): unit quaternions for node.rotation.
    for (const n of json.nodes || []) if (n.rotation) normalizeQuat(n.rotation, 0);
  }

  const glb = toGlb(json, buffers);
  // three.js may print warnings via console.*; keep stdout clean for the JSON.
  const log = console.log;
  console.log = (...a) => console.error(...a);
  let gltf;
  try {
    gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(glb, '', resolve, reject));
  } finally {
    console.log = log;
  }
  const parser = gltf.parser;

  if (normalizeRotations) {
    // SPEC CORRECTION 3 (animated part): normalise rotation keyframes. For CUBICSPLINE only
    // the spline vertices are normalised, never the tangents.
    for (const clip of gltf.animations) {
      for (const track of clip.tracks) {
        if (!(track instanceof THREE.QuaternionKeyframeTrack)) continue;
        const v = Float32Array.from(track.values); // do not touch the shared accessor array
        const cubic = track.createInterpolant.isInterpolantFactoryMethodGLTFCubicSpline === true;
        const n = track.times.length;
        for (let k = 0; k < n; k++) normalizeQuat(v, cubic ? k * 12 + 4 : k * 4);
        track.values = v;
      }
    }
  }

  // Map glTF node index -> three.js object (three.js inserts Groups for multi-primitive
  // meshes and may wrap a mesh in a Bone/Group; parser.associations records the origin).
  const nodeCount = (original.nodes || []).length;
  const nodeObjects = new Array(nodeCount).fill(null);
  const sceneOf = new Array(nodeCount).fill(null);
  for (const scene of gltf.scenes) {
    scene.traverse((o) => {
      const a = parser.associations.get(o);
      if (a && a.nodes !== undefined && nodeObjects[a.nodes] === null) {
        nodeObjects[a.nodes] = o;
        sceneOf[a.nodes] = scene;
      }
    });
  }
  const missing = nodeObjects.map((o, i) => (o ? -1 : i)).filter((i) => i >= 0);
  if (missing.length) throw new Error('nodes not reachable from any scene (unsupported): ' + missing.join(','));

  const parents = new Array(nodeCount).fill(-1);
  (original.nodes || []).forEach((n, i) => (n.children || []).forEach((c) => (parents[c] = i)));

  // Primitive objects of each mesh node: descendants of the node object, not crossing into
  // another glTF node, that carry a `primitives` association; ordered by primitive index.
  const primitiveObjects = nodeObjects.map((obj, i) => {
    if (original.nodes[i].mesh === undefined) return null;
    const found = [];
    const visit = (o, isRoot) => {
      const a = parser.associations.get(o);
      if (!isRoot && a && a.nodes !== undefined) return;
      if (a && a.primitives !== undefined && o.isMesh) found.push([a.primitives, o]);
      for (const c of o.children) visit(c, false);
    };
    visit(obj, true);
    found.sort((x, y) => x[0] - y[0]);
    const expected = original.meshes[original.nodes[i].mesh].primitives.length;
    if (found.length !== expected) {
      throw new Error(`node ${i}: found ${found.length} primitive objects, expected ${expected}`);
    }
    return found.map((f) => f[1]);
  });

  // One mixer per scene (bindings are resolved by name below the mixer root).
  const mixers = gltf.scenes.map((s) => new THREE.AnimationMixer(s));

  return { file, json: original, gltf, parser, nodeObjects, sceneOf, parents, primitiveObjects, mixers };
}

export function clipDuration(asset, clipIndex) {
  return asset.gltf.animations[clipIndex].duration; // max last key time over the clip's tracks
}

// --loop: wrap t into [0, D) with D = max key time of the clip; t = D wraps to 0 (same as
// fmod(t, D) for t >= 0; negative t wraps upward, e.g. -0.25 -> D - 0.25). D = 0 -> 0.
export function wrapTime(t, duration) {
  if (!(duration > 0)) return 0;
  return t - duration * Math.floor(t / duration);
}

function restPose(asset) {
  // Rebuild the static pose: mixer.stopAllAction() restores the original property values.
  for (const m of asset.mixers) m.stopAllAction();
}

export function applyClip(asset, clipIndex, t) {
  restPose(asset);
  if (clipIndex === null) return;
  const clip = asset.gltf.animations[clipIndex];
  if (!clip) throw new Error(`no animation ${clipIndex} (file has ${asset.gltf.animations.length})`);
  // SPEC: clamp outside the key range -> LoopOnce + clampWhenFinished; reset() every time so a
  // previous sample that "finished" the action does not freeze it (paused = true).
  for (const m of asset.mixers) {
    const action = m.clipAction(clip);
    action.reset();
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    m.setTime(t);
  }
}

const _v = new THREE.Vector3();
const _m = new THREE.Matrix4();

// Returns the contract object (see README) plus an optional diagnostics object.
export function pose(asset, clipIndex, t, { diag = null } = {}) {
  applyClip(asset, clipIndex, t);
  for (const s of asset.gltf.scenes) s.updateMatrixWorld(true);

  const nodes = asset.nodeObjects.map((o, i) => ({
    name: asset.json.nodes[i].name ?? null,
    parent: asset.parents[i],
    world: Array.from(o.matrixWorld.elements), // three.js Matrix4.elements is column-major
  }));

  const meshes = [];
  asset.primitiveObjects.forEach((prims, nodeIndex) => {
    if (!prims) return;
    const nodeDef = asset.json.nodes[nodeIndex];
    const skinned = nodeDef.skin !== undefined;
    const primitives = prims.map((mesh) => {
      const count = mesh.geometry.attributes.position.count;
      const out = new Array(count * 3);
      if (skinned && mesh.isSkinnedMesh) {
        // SPEC CORRECTION 2 (glTF 2.0 §3.7.3.3): only joint transforms apply.
        const sk = mesh.skeleton;
        const jointMats = sk.bones.map((b, k) => new THREE.Matrix4().multiplyMatrices(b.matrixWorld, sk.boneInverses[k]));
        const ji = mesh.geometry.attributes.skinIndex;
        const jw = mesh.geometry.attributes.skinWeight;
        let maxDiff = 0;
        for (let i = 0; i < count; i++) {
          THREE.Mesh.prototype.getVertexPosition.call(mesh, i, _v); // morphed, not skinned
          let x = 0, y = 0, z = 0;
          for (let c = 0; c < 4; c++) {
            const w = jw.getComponent(i, c);
            if (w === 0) continue;
            const e = jointMats[ji.getComponent(i, c)].elements;
            x += w * (e[0] * _v.x + e[4] * _v.y + e[8] * _v.z + e[12]);
            y += w * (e[1] * _v.x + e[5] * _v.y + e[9] * _v.z + e[13]);
            z += w * (e[2] * _v.x + e[6] * _v.y + e[10] * _v.z + e[14]);
          }
          out[3 * i] = x; out[3 * i + 1] = y; out[3 * i + 2] = z;
          if (diag) {
            // three.js's own rendering path, for comparison only.
            mesh.getVertexPosition(i, _v).applyMatrix4(mesh.matrixWorld);
            maxDiff = Math.max(maxDiff, Math.abs(_v.x - x), Math.abs(_v.y - y), Math.abs(_v.z - z));
          }
        }
        if (diag) {
          diag.maxAbsDiffSpecVsThreeJsSkinning = Math.max(diag.maxAbsDiffSpecVsThreeJsSkinning ?? 0, maxDiff);
        }
      } else {
        if (skinned) throw new Error(`node ${nodeIndex} has a skin but its primitive has no JOINTS_0/WEIGHTS_0`);
        // Unskinned: world(node) * morphed p. The primitive object's matrixWorld equals the
        // glTF node's world matrix (three.js primitive children have identity local transforms).
        const e = mesh.matrixWorld.elements;
        for (let i = 0; i < count; i++) {
          mesh.getVertexPosition(i, _v);
          out[3 * i] = e[0] * _v.x + e[4] * _v.y + e[8] * _v.z + e[12];
          out[3 * i + 1] = e[1] * _v.x + e[5] * _v.y + e[9] * _v.z + e[13];
          out[3 * i + 2] = e[2] * _v.x + e[6] * _v.y + e[10] * _v.z + e[14];
        }
      }
      return { positions: out };
    });
    meshes.push({ node: nodeIndex, mesh: nodeDef.mesh, primitives });
  });

  let clipName = null;
  if (clipIndex !== null) {
    clipName = asset.json.animations[clipIndex].name ?? asset.gltf.animations[clipIndex].name;
  }
  return { clip: clipName, time: t, nodes, meshes };
}

export function isIdentity(elements, eps = 1e-6) {
  _m.identity();
  return elements.every((v, i) => Math.abs(v - _m.elements[i]) <= eps);
}
