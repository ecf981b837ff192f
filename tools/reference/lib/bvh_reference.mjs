// Reference poser for BVH files, built on three.js (BVHLoader + Object3D/Matrix4/Quaternion).
//
// Who computes what:
//   * three.js BVHLoader (examples/jsm/loaders/BVHLoader.js): parses the HIERARCHY (names,
//     OFFSETs, CHANNELS, End Sites, children in file order) into a Bone tree, and the MOTION
//     block into one position track and one quaternion track per joint. The quaternion of a
//     frame is the product of axis-angle rotations in the order the channels are listed
//     (q = q1 * q2 * q3, i.e. "Zrotation Xrotation Yrotation" => R = Rz * Rx * Ry, intrinsic).
//   * three.js Object3D.updateMatrixWorld: local = T(translation) * R (Matrix4.compose with
//     unit scale), world = parent world * local.
//   * THIS FILE (plain code):
//       - scanHierarchy(): a small scan of the HIERARCHY text that records, per node in file
//         order, its kind, name, OFFSET and channel list. BVHLoader keeps the channel lists
//         to itself (they are not in its result), and we need them to know which joints have
//         position channels. The scan is cross-checked against BVHLoader's Bone tree (same
//         node count, names, parents, offsets); any mismatch is an error.
//       - the frame-count fix (CORRECTION 3), the End Site names (CORRECTION 2), and the
//         position-channel semantics (CORRECTION 1), each marked "CORRECTION" below.
//
// Corrections applied to BVHLoader's reading (each one marked "CORRECTION" below):
//   1. Position channels REPLACE the OFFSET (animkit's convention, as Blender reads them).
//      BVHLoader ADDS them: its position track holds OFFSET + channel values (for every joint,
//      with 0 for missing components). For joints with at least one position channel the
//      OFFSET is subtracted again, so translation = channel values (missing components 0);
//      joints without position channels keep translation = OFFSET.
//   2. End Sites: BVHLoader keeps them as Bones (in file order), all named "ENDSITE". They are
//      renamed "<parent name>_end".
//   3. Frame count: BVHLoader reads exactly as many data lines as the "Frames:" header says
//      (and throws if there are fewer). Like animkit, every data line is used: if the count of
//      data lines differs from the header, the header is rewritten to the real count before
//      the text is given to BVHLoader (a warning is returned, see `warnings`).
//   4. Precision: three.js stores keyframe tracks as Float32Array. While BVHLoader runs,
//      KeyframeTrack's buffer types are switched to Float64Array so that the reference keeps
//      the file's values and the quaternions in double precision (set { float32Tracks: true }
//      to keep three.js's default; the difference is reported in README.md).
//   Not a correction, but a choice: frames are read from the tracks by index (frame N = key N),
//   not sampled by time with AnimationMixer. Sampling by time would go through float key times
//   and PropertyBinding, which cannot bind names containing ':' (mixamorig:Hips).

import fs from 'node:fs';
import * as THREE from 'three';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';

function fail(file, lineNo, msg) {
  throw new Error(`${file}:${lineNo}: ${msg}`);
}

// Scans the text (any of LF / CRLF / CR line ends, spaces or tabs). Returns
// { nodes: [{kind: 'ROOT'|'JOINT'|'END', name, parent, offset:[x,y,z], channels:[...]}],
//   channelCount, headerFrames, framesLine, frameTime, dataLines: [line indices] }.
export function scanHierarchy(lines, file = 'bvh') {
  const nodes = [];
  const stack = []; // indices of open nodes
  let i = 0;
  const next = () => {
    while (i < lines.length && lines[i].trim() === '') i++;
    if (i >= lines.length) fail(file, i, 'unexpected end of file');
    return lines[i++].trim();
  };
  if (next() !== 'HIERARCHY') fail(file, i, 'HIERARCHY expected');
  let pending = null; // node waiting for its '{'
  for (;;) {
    const line = next();
    const tok = line.split(/\s+/);
    const kw = tok[0].toUpperCase();
    if (kw === 'ROOT' || kw === 'JOINT') {
      if (kw === 'ROOT' && (stack.length || nodes.length)) fail(file, i, 'only one ROOT is supported (BVHLoader reads one root)');
      if (tok.length !== 2) fail(file, i, `joint name with whitespace or missing: "${line}" (BVHLoader keeps only the first word)`);
      pending = { kind: kw, name: tok[1], parent: stack.length ? stack[stack.length - 1] : -1, offset: null, channels: [] };
    } else if (kw === 'END' && tok[1] && tok[1].toUpperCase() === 'SITE') {
      if (!stack.length) fail(file, i, 'End Site outside a joint');
      pending = { kind: 'END', name: null, parent: stack[stack.length - 1], offset: null, channels: [] };
    } else if (line === '{') {
      if (!pending) fail(file, i, 'unexpected {');
      stack.push(nodes.length);
      nodes.push(pending);
      pending = null;
    } else if (kw === 'OFFSET') {
      const n = nodes[stack[stack.length - 1]];
      if (!n || n.offset || tok.length !== 4) fail(file, i, 'bad OFFSET');
      n.offset = tok.slice(1).map(parseFloat);
      if (!n.offset.every(Number.isFinite)) fail(file, i, 'bad OFFSET value');
    } else if (kw === 'CHANNELS') {
      const n = nodes[stack[stack.length - 1]];
      const count = parseInt(tok[1], 10);
      if (!n || n.kind === 'END' || tok.length !== count + 2) fail(file, i, 'bad CHANNELS');
      for (const c of tok.slice(2)) if (!/^[XYZ](position|rotation)$/.test(c)) fail(file, i, `unknown channel ${c}`);
      n.channels = tok.slice(2);
    } else if (line === '}') {
      if (!stack.length) fail(file, i, 'unexpected }');
      const n = nodes[stack.pop()];
      if (!n.offset) fail(file, i, 'node without OFFSET');
      if (!stack.length) break;
    } else {
      fail(file, i, `unexpected line "${line}"`);
    }
  }
  if (next() !== 'MOTION') fail(file, i, 'MOTION expected');
  const fl = next();
  const framesLine = i - 1;
  const fm = /^Frames:\s*(\d+)$/i.exec(fl);
  if (!fm) fail(file, i, 'Frames: expected');
  const ft = next().split(/\s+/);
  if (ft.length !== 3 || ft[0] !== 'Frame' || ft[1] !== 'Time:') fail(file, i, 'Frame Time: expected');
  const frameTime = parseFloat(ft[2]);
  if (!(frameTime > 0)) fail(file, i, 'bad Frame Time');
  const channelCount = nodes.reduce((s, n) => s + n.channels.length, 0);
  const dataLines = [];
  for (; i < lines.length; i++) {
    const t = lines[i].trim();
    if (t === '') continue;
    const v = t.split(/\s+/);
    if (v.length !== channelCount) fail(file, i + 1, `frame line has ${v.length} values, expected ${channelCount}`);
    if (!v.every((x) => Number.isFinite(Number(x)))) fail(file, i + 1, 'non-numeric frame value');
    dataLines.push(i);
  }
  return { nodes, channelCount, headerFrames: parseInt(fm[1], 10), framesLine, frameTime, dataLines };
}

// Loads FILE. Returns { file, nodes: [{name, parent}], frameCount, frameTime, headerFrames,
// warnings, poseFrame(n) -> [{name, parent, world: [16]}] }.
export function loadBvh(file, { float32Tracks = false } = {}) {
  const text = fs.readFileSync(file, 'utf8');
  const lines = text.split(/\r\n|\r|\n/);
  const scan = scanHierarchy(lines, file);
  const warnings = [];

  // CORRECTION 3: make the "Frames:" header match the data lines that follow.
  let parseText = text;
  const frameCount = scan.dataLines.length;
  if (frameCount !== scan.headerFrames) {
    warnings.push(`header says Frames: ${scan.headerFrames} but ${frameCount} data lines follow; all ${frameCount} are used`);
    const fixed = lines.slice();
    fixed[scan.framesLine] = `Frames: ${frameCount}`;
    parseText = fixed.join('\n');
  }
  if (frameCount === 0) throw new Error(`${file}: no frames`); // KeyframeTrack needs >= 1 key

  // CORRECTION 4: keep BVHLoader's track values in double precision while it runs.
  const proto = THREE.KeyframeTrack.prototype;
  const saved = [proto.TimeBufferType, proto.ValueBufferType];
  if (!float32Tracks) { proto.TimeBufferType = Float64Array; proto.ValueBufferType = Float64Array; }
  let result;
  try {
    result = new BVHLoader().parse(parseText);
  } finally {
    [proto.TimeBufferType, proto.ValueBufferType] = saved;
  }
  const bones = result.skeleton.bones; // file order (depth first), End Sites included
  const tracks = result.clip.tracks;   // per non-End-Site joint: position, quaternion

  // Cross-check BVHLoader's tree against the scan.
  if (bones.length !== scan.nodes.length) throw new Error(`${file}: BVHLoader has ${bones.length} nodes, scan has ${scan.nodes.length}`);
  const index = new Map(bones.map((b, k) => [b, k]));
  const joints = [];
  let t = 0;
  scan.nodes.forEach((n, k) => {
    const b = bones[k];
    const parent = b.parent ? index.get(b.parent) : -1;
    if (parent !== n.parent) throw new Error(`${file}: node ${k} parent ${parent} vs scan ${n.parent}`);
    if (n.kind === 'END' ? b.name !== 'ENDSITE' : b.name !== n.name) throw new Error(`${file}: node ${k} name "${b.name}" vs scan "${n.name}"`);
    if (b.position.x !== n.offset[0] || b.position.y !== n.offset[1] || b.position.z !== n.offset[2]) throw new Error(`${file}: node ${k} offset differs`);
    const j = { bone: b, offset: b.position.clone(), end: n.kind === 'END', hasPosition: n.channels.some((c) => c.endsWith('position')) };
    if (!j.end) {
      j.pos = tracks[t++]; j.rot = tracks[t++];
      if (j.pos.name !== `${b.name}.position` || j.rot.name !== `${b.name}.quaternion`) throw new Error(`${file}: track order unexpected at ${b.name}`);
      if (j.pos.values.length !== 3 * frameCount || j.rot.values.length !== 4 * frameCount) throw new Error(`${file}: track length unexpected at ${b.name}`);
    }
    joints.push(j);
  });
  if (t !== tracks.length) throw new Error(`${file}: ${tracks.length - t} unmatched tracks`);

  // CORRECTION 2: End Site names.
  const nodes = scan.nodes.map((n) => ({
    name: n.kind === 'END' ? `${scan.nodes[n.parent].name}_end` : n.name,
    parent: n.parent,
  }));

  const root = bones[0];
  const p1 = new THREE.Vector3(), q1 = new THREE.Quaternion();
  // Frame f exactly (key f of every track). `between` is for diagnostics only: s in (−1, 1)
  // blends towards key f+1 (s > 0) or f−1 (s < 0): lerp of translations, slerp of rotations.
  function poseFrame(f, between = 0) {
    if (!Number.isInteger(f) || f < 0 || f >= frameCount) throw new Error(`frame ${f} out of range (0..${frameCount - 1})`);
    const g = between > 0 ? Math.min(f + 1, frameCount - 1) : Math.max(f - 1, 0), s = Math.abs(between);
    for (const j of joints) {
      const b = j.bone;
      b.scale.set(1, 1, 1);
      if (j.end) { b.position.copy(j.offset); b.quaternion.identity(); continue; }
      const p = j.pos.values, q = j.rot.values;
      b.position.fromArray(p, 3 * f);
      b.quaternion.fromArray(q, 4 * f);
      if (s) { b.position.lerp(p1.fromArray(p, 3 * g), s); b.quaternion.slerp(q1.fromArray(q, 4 * g), s); }
      // CORRECTION 1: BVHLoader's position track = OFFSET + channel values. animkit (like
      // Blender) uses the channel values INSTEAD of the OFFSET, so take the OFFSET out again.
      // (Joints without position channels: the track is just OFFSET, which is kept.)
      if (j.hasPosition) b.position.sub(j.offset);
    }
    root.updateMatrixWorld(true); // local = T * R (compose, scale 1); world = parent * local
    return nodes.map((n, k) => ({ name: n.name, parent: n.parent, world: Array.from(bones[k].matrixWorld.elements) }));
  }

  // Self-check, independent of BVHLoader's MOTION reading: rebuild every local matrix of frame f
  // from the raw numbers of data line f (Matrix4.makeRotationX/Y/Z multiplied in the order the
  // channels are listed; translation = the position channel values, missing components 0, or
  // the OFFSET if the joint has none) and return the largest |difference| to the local matrices
  // poseFrame(f) produced.
  const m = new THREE.Matrix4(), r = new THREE.Matrix4();
  function checkLocals(f) {
    poseFrame(f);
    const v = lines[scan.dataLines[f]].trim().split(/\s+/).map(Number);
    let col = 0, worst = 0;
    scan.nodes.forEach((n, k) => {
      m.identity();
      const t = n.channels.some((c) => c.endsWith('position')) ? [0, 0, 0] : n.offset.slice();
      for (const c of n.channels) {
        const x = v[col++];
        if (c.endsWith('position')) t['XYZ'.indexOf(c[0])] = x;
        else m.multiply(c[0] === 'X' ? r.makeRotationX(x * Math.PI / 180) : c[0] === 'Y' ? r.makeRotationY(x * Math.PI / 180) : r.makeRotationZ(x * Math.PI / 180));
      }
      m.setPosition(t[0], t[1], t[2]);
      const e = bones[k].matrix.elements;
      m.elements.forEach((x, i) => { worst = Math.max(worst, Math.abs(x - e[i])); });
    });
    return worst;
  }

  // The motion as a three.js clip that plays what poseFrame() shows (CORRECTION 1 applied to the
  // position tracks), on BVHLoader's skeleton: what three.js's own tools (AnimationMixer,
  // SkeletonUtils) are given.
  function correctedClip() {
    const out = [];
    for (const j of joints) {
      if (j.end) continue;
      const v = Float32Array.from(j.pos.values);
      if (j.hasPosition)
        for (let f = 0; f < frameCount; ++f) {
          v[3 * f] -= j.offset.x; v[3 * f + 1] -= j.offset.y; v[3 * f + 2] -= j.offset.z;
        }
      out.push(new THREE.VectorKeyframeTrack(j.pos.name, Float32Array.from(j.pos.times), v));
      out.push(new THREE.QuaternionKeyframeTrack(j.rot.name, Float32Array.from(j.rot.times), Float32Array.from(j.rot.values)));
    }
    return new THREE.AnimationClip(result.clip.name, -1, out);
  }

  return { file, nodes, frameCount, frameTime: scan.frameTime, headerFrames: scan.headerFrames, warnings, poseFrame, checkLocals,
           skeleton: result.skeleton, bones, correctedClip };
}
