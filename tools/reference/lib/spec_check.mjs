// A second, deliberately naive implementation of the glTF 2.0 pose formulas, written from the
// spec text only (no three.js), used by check_assets.mjs to cross-check pose.mjs.
// Only the container reader (readContainer) is shared with the three.js path.
//   accessors ....... spec §3.6.2 (byteStride, normalized integers §3.11, sparse §3.6.2.3)
//   node transforms . spec §3.5.3 (matrix, or T * R * S)
//   skins ........... spec §3.7.3 (sum_k w_k * world(joint_k) * IBM_k; mesh node transform ignored)
//   morph targets ... spec §3.7.2.2 (base + sum_i w_i * target_i)
//   animation ....... spec §3.11 + Appendix C (LINEAR/slerp, STEP, CUBICSPLINE * t_d)
import { readContainer } from './reference.mjs';

const COMP = {
  5120: [Int8Array, 1, 127], 5121: [Uint8Array, 1, 255], 5122: [Int16Array, 2, 32767],
  5123: [Uint16Array, 2, 65535], 5125: [Uint32Array, 4, 4294967295], 5126: [Float32Array, 4, 0],
};
const NCOMP = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };

function readRaw(bufs, json, bvIndex, byteOffset, componentType, n, count, strideOverride) {
  const [T, size] = COMP[componentType];
  const out = new Float64Array(count * n);
  if (bvIndex === undefined) return out;
  const bv = json.bufferViews[bvIndex];
  const buf = bufs[bv.buffer];
  const dv = new DataView(buf.buffer, buf.byteOffset + (bv.byteOffset || 0) + (byteOffset || 0));
  const stride = strideOverride ?? (bv.byteStride || size * n);
  const get = {
    5120: (o) => dv.getInt8(o), 5121: (o) => dv.getUint8(o), 5122: (o) => dv.getInt16(o, true),
    5123: (o) => dv.getUint16(o, true), 5125: (o) => dv.getUint32(o, true), 5126: (o) => dv.getFloat32(o, true),
  }[componentType];
  void T;
  for (let i = 0; i < count; i++) for (let c = 0; c < n; c++) out[i * n + c] = get(i * stride + c * size);
  return out;
}

export function makeReader(file) {
  const { json, buffers } = readContainer(file);
  const cache = new Map();
  function accessor(index) {
    if (cache.has(index)) return cache.get(index);
    const a = json.accessors[index];
    const n = NCOMP[a.type];
    const data = readRaw(buffers, json, a.bufferView, a.byteOffset, a.componentType, n, a.count);
    if (a.sparse) {
      const s = a.sparse;
      const idx = readRaw(buffers, json, s.indices.bufferView, s.indices.byteOffset, s.indices.componentType, 1, s.count, COMP[s.indices.componentType][1]);
      const val = readRaw(buffers, json, s.values.bufferView, s.values.byteOffset, a.componentType, n, s.count, COMP[a.componentType][1] * n);
      for (let i = 0; i < s.count; i++) for (let c = 0; c < n; c++) data[idx[i] * n + c] = val[i * n + c];
    }
    if (a.normalized) {
      // spec §3.11: signed -> max(c / max, -1), unsigned -> c / max
      const max = COMP[a.componentType][2];
      for (let i = 0; i < data.length; i++) data[i] = Math.max(data[i] / max, -1);
    }
    const r = { data, n, count: a.count };
    cache.set(index, r);
    return r;
  }
  return { json, accessor };
}

// ---- 4x4 column-major helpers ----
export function mul(a, b) {
  const r = new Array(16).fill(0);
  for (let c = 0; c < 4; c++) for (let rI = 0; rI < 4; rI++) {
    let s = 0;
    for (let k = 0; k < 4; k++) s += a[k * 4 + rI] * b[c * 4 + k];
    r[c * 4 + rI] = s;
  }
  return r;
}
function trs(t, q, s) {
  const [x, y, z, w] = q;
  return [
    (1 - 2 * (y * y + z * z)) * s[0], (2 * (x * y + z * w)) * s[0], (2 * (x * z - y * w)) * s[0], 0,
    (2 * (x * y - z * w)) * s[1], (1 - 2 * (x * x + z * z)) * s[1], (2 * (y * z + x * w)) * s[1], 0,
    (2 * (x * z + y * w)) * s[2], (2 * (y * z - x * w)) * s[2], (1 - 2 * (x * x + y * y)) * s[2], 0,
    t[0], t[1], t[2], 1,
  ];
}
function normq(q) { const l = Math.hypot(...q); return l > 0 ? q.map((v) => v / l) : q; }
function apply(m, p) {
  return [0, 1, 2].map((r) => m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
}

// ---- Appendix C sampling ----
function slerp(a, b, t) {
  let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  const sgn = d < 0 ? -1 : 1;
  d = Math.min(1, Math.abs(d));
  const ang = Math.acos(d);
  if (ang < 1e-9) return normq(a.map((v, i) => v * (1 - t) + sgn * b[i] * t));
  const s0 = Math.sin(ang * (1 - t)) / Math.sin(ang), s1 = sgn * Math.sin(ang * t) / Math.sin(ang);
  return a.map((v, i) => s0 * v + s1 * b[i]);
}

function sample(reader, sampler, t, path, normalizeRotations) {
  const times = reader.accessor(sampler.input).data;
  const out = reader.accessor(sampler.output);
  const interp = sampler.interpolation || 'LINEAR';
  const cubic = interp === 'CUBICSPLINE';
  const n = out.data.length / times.length / (cubic ? 3 : 1); // values per key
  const key = (k, part = 1) => {
    const base = cubic ? (k * 3 + part) * n : k * n;
    return Array.from(out.data.subarray(base, base + n));
  };
  const isRot = path === 'rotation';
  const fix = (v) => (isRot && normalizeRotations ? normq(v) : v);
  const last = times.length - 1;
  if (t <= times[0]) return fix(key(0));
  if (t >= times[last]) return fix(key(last));
  let k = 0;
  while (k < last - 1 && !(t < times[k + 1])) k++;
  const td = times[k + 1] - times[k];
  const u = (t - times[k]) / td;
  if (interp === 'STEP') return fix(key(k));
  if (interp === 'LINEAR') {
    const a = fix(key(k)), b = fix(key(k + 1));
    return isRot ? slerp(a, b, u) : a.map((v, i) => v * (1 - u) + b[i] * u);
  }
  const p0 = key(k, 1), m0 = key(k, 2).map((v) => v * td), p1 = key(k + 1, 1), m1 = key(k + 1, 0).map((v) => v * td);
  const u2 = u * u, u3 = u2 * u;
  const r = p0.map((_, i) => (2 * u3 - 3 * u2 + 1) * p0[i] + (u3 - 2 * u2 + u) * m0[i] + (-2 * u3 + 3 * u2) * p1[i] + (u3 - u2) * m1[i]);
  return isRot ? normq(r) : r;
}

export function specPose(reader, clipIndex, t, { normalizeRotations = true } = {}) {
  const json = reader.json;
  const nodes = json.nodes || [];
  const local = nodes.map((n) => ({
    T: n.translation || [0, 0, 0],
    R: n.rotation ? (normalizeRotations ? normq(n.rotation) : n.rotation) : [0, 0, 0, 1],
    S: n.scale || [1, 1, 1],
    W: n.weights || (n.mesh !== undefined ? json.meshes[n.mesh].weights : undefined),
  }));
  if (clipIndex !== null) {
    const anim = json.animations[clipIndex];
    for (const ch of anim.channels) {
      if (ch.target.node === undefined) continue;
      const v = sample(reader, anim.samplers[ch.sampler], t, ch.target.path, normalizeRotations);
      const L = local[ch.target.node];
      if (ch.target.path === 'translation') L.T = v;
      else if (ch.target.path === 'rotation') L.R = v;
      else if (ch.target.path === 'scale') L.S = v;
      else if (ch.target.path === 'weights') L.W = v;
    }
  }
  const parents = new Array(nodes.length).fill(-1);
  nodes.forEach((n, i) => (n.children || []).forEach((c) => (parents[c] = i)));
  const world = new Array(nodes.length);
  const get = (i) => {
    if (world[i]) return world[i];
    const n = nodes[i];
    const animated = clipIndex !== null && json.animations[clipIndex].channels.some((c) => c.target.node === i && c.target.path !== 'weights');
    const m = n.matrix && !animated ? n.matrix.slice() : trs(local[i].T, local[i].R, local[i].S);
    world[i] = parents[i] >= 0 ? mul(get(parents[i]), m) : m;
    return world[i];
  };
  nodes.forEach((_, i) => get(i));

  const meshes = [];
  nodes.forEach((n, ni) => {
    if (n.mesh === undefined) return;
    const mesh = json.meshes[n.mesh];
    const skin = n.skin !== undefined ? json.skins[n.skin] : null;
    let jointMats = null;
    if (skin) {
      const ibm = skin.inverseBindMatrices !== undefined ? reader.accessor(skin.inverseBindMatrices).data : null;
      jointMats = skin.joints.map((j, k) => mul(world[j], ibm ? Array.from(ibm.subarray(k * 16, k * 16 + 16)) : trs([0, 0, 0], [0, 0, 0, 1], [1, 1, 1])));
    }
    const primitives = mesh.primitives.map((prim) => {
      const pos = reader.accessor(prim.attributes.POSITION);
      const p = Float64Array.from(pos.data);
      const w = local[ni].W || [];
      (prim.targets || []).forEach((tg, i) => {
        if (!w[i] || tg.POSITION === undefined) return;
        const d = reader.accessor(tg.POSITION).data;
        for (let k = 0; k < p.length; k++) p[k] += w[i] * d[k];
      });
      const outP = new Array(p.length);
      for (let v = 0; v < pos.count; v++) {
        const pv = [p[3 * v], p[3 * v + 1], p[3 * v + 2]];
        let r;
        if (skin) {
          r = [0, 0, 0];
          for (let set = 0; prim.attributes['JOINTS_' + set] !== undefined; set++) {
            const J = reader.accessor(prim.attributes['JOINTS_' + set]).data;
            const Wt = reader.accessor(prim.attributes['WEIGHTS_' + set]).data;
            for (let c = 0; c < 4; c++) {
              const wt = Wt[v * 4 + c];
              if (wt === 0) continue;
              const q = apply(jointMats[J[v * 4 + c]], pv);
              r[0] += wt * q[0]; r[1] += wt * q[1]; r[2] += wt * q[2];
            }
          }
        } else {
          r = apply(world[ni], pv);
        }
        outP[3 * v] = r[0]; outP[3 * v + 1] = r[1]; outP[3 * v + 2] = r[2];
      }
      return { positions: outP };
    });
    meshes.push({ node: ni, mesh: n.mesh, primitives });
  });
  return { world, meshes, parents };
}
