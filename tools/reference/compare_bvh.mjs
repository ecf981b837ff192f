#!/usr/bin/env node
// Compares `animkit pose FILE --frame N --json` with the BVH reference (bvh_pose.mjs) on every
// BVH file of the shared data, at a few frames spread over each file (first and last included).
//
// Usage: node tools/reference/compare_bvh.mjs [ANIMKIT] [--tol T] [--per-file N] [--data DIR]
//                                             [--json] [FILE.bvh ...]
//   ANIMKIT     path of the animkit binary (default: build/animkit relative to the repo root)
//   --tol T     allowed max world-position difference / skeleton height (default 1e-5)
//   --per-file N  frames per file (default 8)
//   --data DIR  shared data folder (default: ../../../shared/data from this folder); files =
//               DIR/bvh/**/*.bvh and DIR/gltf/blender/blender_arm.bvh, unless FILEs are given
//   --json      also print one JSON line per file with the details
// Height = largest extent (max − min over x, y or z) of the reference's joint and End Site
// positions at frame 0. Also checked: node count, names, parents (exactly), the rotation part
// of the world matrices (max abs difference, reported), and "time" (relative difference, reported).
// "self": the reference's local matrices at the checked frames against matrices rebuilt from
// the raw numbers of the data lines (lib/bvh_reference.mjs checkLocals; must be < 1e-9).
// "explained" (diagnostic only, not used for the exit status): animkit samples --frame N at
// t = N × float32(Frame Time), rounded to float32, while key N of its clip sits at
// float32(N × Frame Time). When the two differ (by a float32 ulp), animkit blends a fraction
// s = (t − key N) / (key N±1 − key N) of the neighbouring frame in. The column gives the
// difference to the reference blended by that s (lerp translation, slerp rotation), and the
// largest s seen.
// Exit status: 0 all within tolerance, 1 any disagreement (or structure mismatch), 2 could not run.
import fs from 'node:fs';
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { loadBvh } from './lib/bvh_reference.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, '../..');

function usage(msg) {
  if (msg) process.stderr.write(`compare_bvh.mjs: ${msg}\n`);
  process.stderr.write('usage: node compare_bvh.mjs [ANIMKIT] [--tol T] [--per-file N] [--data DIR] [--json] [FILE.bvh ...]\n');
  process.exit(2);
}

let animkit = null, tol = 1e-5, perFile = 8, dataDir = path.resolve(here, '../../../shared/data'), jsonOut = false;
const files = [];
const args = process.argv.slice(2);
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === '--tol') { tol = Number(args[++i]); if (!(tol >= 0)) usage('bad --tol'); }
  else if (a === '--per-file') { perFile = Number(args[++i]); if (!Number.isInteger(perFile) || perFile < 1) usage('bad --per-file'); }
  else if (a === '--data') { dataDir = path.resolve(args[++i] ?? usage('--data needs a folder')); }
  else if (a === '--json') jsonOut = true;
  else if (a === '-h' || a === '--help') usage();
  else if (a.startsWith('--')) usage(`unknown option ${a}`);
  else if (a.endsWith('.bvh')) files.push(path.resolve(a));
  else if (animkit === null) animkit = path.resolve(a);
  else usage(`unexpected argument ${a}`);
}
if (animkit === null) animkit = path.join(repo, 'build/animkit');

function findBvh(dir) {
  const out = [];
  for (const e of fs.readdirSync(dir, { withFileTypes: true })) {
    const p = path.join(dir, e.name);
    if (e.isDirectory()) out.push(...findBvh(p));
    else if (e.name.endsWith('.bvh')) out.push(p);
  }
  return out;
}
if (!files.length) {
  files.push(...findBvh(path.join(dataDir, 'bvh')).sort());
  const arm = path.join(dataDir, 'gltf/blender/blender_arm.bvh');
  if (fs.existsSync(arm)) files.push(arm);
}
if (!files.length) usage(`no .bvh files under ${dataDir}`);

const sleep = (ms) => Atomics.wait(new Int32Array(new SharedArrayBuffer(4)), 0, 0, ms);

// animkit may be rebuilt while this runs: retry for a while if the binary is missing or busy.
function runAnimkit(file, frame) {
  for (let attempt = 0; ; attempt++) {
    const r = spawnSync(animkit, ['pose', file, '--frame', String(frame), '--json'], { encoding: 'utf8', maxBuffer: 1 << 28 });
    const missing = r.error && ['ENOENT', 'ETXTBSY', 'EACCES'].includes(r.error.code);
    if ((missing || r.signal) && attempt < 40) { sleep(500); continue; }
    if (r.error) throw new Error(`cannot run ${animkit}: ${r.error.message}`);
    if (r.status !== 0) throw new Error(`animkit exit ${r.status} on ${file} --frame ${frame}: ${r.stderr.trim()}`);
    return { out: JSON.parse(r.stdout), stderr: r.stderr.trim() };
  }
}

function runReference(file) {
  const r = spawnSync(process.execPath, [path.join(here, 'bvh_pose.mjs'), file, '--spread', String(perFile)],
    { encoding: 'utf8', maxBuffer: 1 << 28 });
  if (r.status !== 0) throw new Error(`bvh_pose.mjs failed on ${file}: ${r.stderr.trim()}`);
  return { out: JSON.parse(r.stdout), stderr: r.stderr.trim() };
}

function height(nodes) {
  let h = 0;
  for (let a = 0; a < 3; a++) {
    const v = nodes.map((n) => n.world[12 + a]);
    h = Math.max(h, Math.max(...v) - Math.min(...v));
  }
  return h || 1;
}

// Diagnostic (see the header): the reference blended the way animkit's time rounding blends.
function explain(bvh, refOut, akOut, h) {
  const F = bvh.frameCount, key = (k) => Math.fround(k * bvh.frameTime);
  let maxRel = 0, maxS = 0;
  refOut.forEach((o, i) => {
    const f = o.frame, t = Math.fround(akOut[i].time);
    let s = 0;
    if (t > key(f) && f + 1 < F) s = (t - key(f)) / (key(f + 1) - key(f));
    else if (t < key(f) && f > 0) s = -(key(f) - t) / (key(f) - key(f - 1));
    const r = bvh.poseFrame(f, s);
    akOut[i].nodes.forEach((a, k) => {
      const w = r[k].world;
      maxRel = Math.max(maxRel, Math.hypot(a.world[12] - w[12], a.world[13] - w[13], a.world[14] - w[14]) / h);
    });
    if (Math.abs(s) > Math.abs(maxS)) maxS = s;
  });
  return { maxRel, maxBlend: maxS };
}

const fmt = (x, d = 2) => (x === 0 ? '0' : x.toExponential(d));
const rows = [];
let bad = false;
const tStart = performance.now();
try {
  for (const file of files) {
    const t0 = performance.now();
    const ref = runReference(file);
    const t1 = performance.now();
    const frames = ref.out.map((o) => o.frame);
    const h = height(ref.out[0].nodes);
    const row = {
      file: path.relative(dataDir, file).startsWith('..') ? file : path.relative(dataDir, file),
      nodes: ref.out[0].nodes.length, frames, height: h, maxPos: 0, maxRel: 0, worst: null,
      maxRot: 0, maxTimeRel: 0, structure: 'ok', refWarning: ref.stderr, animkitWarning: '',
    };
    const akOut = [];
    for (const o of ref.out) {
      const ak = runAnimkit(file, o.frame);
      akOut.push(ak.out);
      if (ak.stderr) row.animkitWarning = ak.stderr;
      const an = ak.out.nodes;
      if (an.length !== o.nodes.length) { row.structure = `node count ${an.length} vs ${o.nodes.length}`; break; }
      for (let k = 0; k < an.length; k++) {
        const a = an[k], r = o.nodes[k];
        if (a.name !== r.name || a.parent !== r.parent) {
          row.structure = `node ${k}: animkit ${a.name}/${a.parent} vs reference ${r.name}/${r.parent}`;
          break;
        }
        const d = Math.hypot(a.world[12] - r.world[12], a.world[13] - r.world[13], a.world[14] - r.world[14]);
        if (d > row.maxPos || row.worst === null) {
          row.maxPos = Math.max(row.maxPos, d);
          row.worst = { frame: o.frame, node: r.name, animkit: a.world.slice(12, 15), reference: r.world.slice(12, 15) };
        }
        for (const c of [0, 1, 2, 4, 5, 6, 8, 9, 10]) row.maxRot = Math.max(row.maxRot, Math.abs(a.world[c] - r.world[c]));
      }
      if (row.structure !== 'ok') break;
      row.maxTimeRel = Math.max(row.maxTimeRel, o.time === 0 ? Math.abs(ak.out.time) : Math.abs(ak.out.time - o.time) / o.time);
    }
    const t2 = performance.now();
    row.maxRel = row.maxPos / h;
    row.ok = row.structure === 'ok' && row.maxRel <= tol;
    if (row.structure === 'ok') {
      const bvh = loadBvh(file);
      row.self = Math.max(...frames.map((f) => bvh.checkLocals(f)));
      if (!(row.self < 1e-9)) { row.ok = false; row.structure = `self-check ${row.self}`; }
      row.explained = explain(bvh, ref.out, akOut, h);
    }
    row.seconds = { reference: (t1 - t0 + performance.now() - t2) / 1000, animkit: (t2 - t1) / 1000 };
    if (!row.ok) bad = true;
    rows.push(row);
  }
} catch (e) {
  process.stderr.write(`compare_bvh.mjs: error: ${e && e.message ? e.message : e}\n`);
  process.exit(2);
}

const header = ['file', 'nodes', 'frames checked', 'height', 'max |Δpos|', '/height', 'worst (frame, node)', 'max |Δrot|', 'Δtime rel', 'self', 'explained /height (max s)', 'ref s', 'ak s', 'ok'];
const table = rows.map((r) => [
  r.file, String(r.nodes), `${r.frames.length} (0..${r.frames[r.frames.length - 1]})`, r.height.toPrecision(4),
  fmt(r.maxPos), fmt(r.maxRel), r.worst ? `${r.worst.frame}, ${r.worst.node}` : '-', fmt(r.maxRot), fmt(r.maxTimeRel, 1),
  r.self !== undefined ? fmt(r.self, 0) : '-',
  r.explained ? `${fmt(r.explained.maxRel)} (${fmt(r.explained.maxBlend, 1)})` : '-',
  r.seconds.reference.toFixed(2), r.seconds.animkit.toFixed(2), r.ok ? 'yes' : (r.structure !== 'ok' ? `NO: ${r.structure}` : 'NO'),
]);
const widths = header.map((hd, c) => Math.max(hd.length, ...table.map((t) => t[c].length)));
const line = (cells) => '| ' + cells.map((x, c) => x.padEnd(widths[c])).join(' | ') + ' |';
console.log(line(header));
console.log('|' + widths.map((w) => '-'.repeat(w + 2)).join('|') + '|');
for (const t of table) console.log(line(t));
for (const r of rows) {
  if (r.animkitWarning) console.log(`animkit stderr on ${r.file}: ${r.animkitWarning}`);
  if (r.refWarning) console.log(`reference stderr on ${r.file}: ${r.refWarning}`);
  if (!r.ok && r.worst) console.log(`DISAGREEMENT ${r.file}: frame ${r.worst.frame}, ${r.worst.node}: animkit ${JSON.stringify(r.worst.animkit)} vs reference ${JSON.stringify(r.worst.reference)}`);
}
if (jsonOut) for (const r of rows) console.log(JSON.stringify(r));
console.log(`tolerance ${tol} × height; ${rows.length} files; ${((performance.now() - tStart) / 1000).toFixed(1)} s; animkit = ${animkit}`);
process.exit(bad ? 1 : 0);
