#!/usr/bin/env node
// Usage:
//   node tools/reference/bvh_pose.mjs FILE.bvh [--frames 0,5,10 | --all-frames | --spread N] [--stride K]
//        [--spread N] [--info] [--float32-tracks]
// Prints a JSON array, one object per frame:
//   {"frame": N, "time": N * FrameTime, "nodes": [{"name", "parent", "world": [16, column-major]}]}
// Nodes in file order; each End Site is a node "<parent name>_end" where it appears in the file.
// Frame selection: --frames LIST; --all-frames (every frame); --stride K (every K-th frame,
// 0, K, 2K, ...; with --frames: every K-th entry of the list); --spread N (N frames spread
// evenly over the file, first and last included: round(k * (F - 1) / (N - 1))). Default: frame 0.
// --info           : print {"file", "frames", "headerFrames", "frameTime", "nodes": [{name, parent}],
//                    "warnings"} instead of poses.
// --float32-tracks : keep three.js's Float32Array keyframe storage (see lib/bvh_reference.mjs).
// Warnings (e.g. frame count differs from the header) go to stderr. Exit 1 on error, 2 on usage.
import { loadBvh } from './lib/bvh_reference.mjs';

function usage(msg) {
  if (msg) process.stderr.write(`bvh_pose.mjs: ${msg}\n`);
  process.stderr.write('usage: node bvh_pose.mjs FILE.bvh [--frames 0,5,10 | --all-frames | --spread N] [--stride K] [--info] [--float32-tracks]\n');
  process.exit(2);
}
function parseIndex(s, what) {
  if (s === undefined || !/^\d+$/.test(s.trim())) usage(`bad ${what}: ${s}`);
  return Number(s.trim());
}

const args = process.argv.slice(2);
let file = null, frames = null, all = false, stride = 1, spread = 0, info = false, float32Tracks = false;
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === '--frames') {
    const s = args[++i];
    if (s === undefined) usage('--frames needs a list');
    frames = s.split(',').map((x) => parseIndex(x, 'frame'));
  } else if (a === '--frame') frames = [parseIndex(args[++i], 'frame')];
  else if (a === '--all-frames') all = true;
  else if (a === '--stride') { stride = parseIndex(args[++i], 'stride'); if (stride < 1) usage('--stride must be >= 1'); }
  else if (a === '--spread') { spread = parseIndex(args[++i], 'spread'); if (spread < 1) usage('--spread must be >= 1'); }
  else if (a === '--info') info = true;
  else if (a === '--float32-tracks') float32Tracks = true;
  else if (a === '-h' || a === '--help') usage();
  else if (a.startsWith('--')) usage(`unknown option ${a}`);
  else if (file === null) file = a;
  else usage(`unexpected argument ${a}`);
}
if (file === null) usage('missing FILE');
if ((all ? 1 : 0) + (frames ? 1 : 0) + (spread ? 1 : 0) > 1) usage('--frames, --all-frames and --spread exclude each other');

// A closed pipe (e.g. `| head`) is not an error.
process.stdout.on('error', (e) => { if (e.code === 'EPIPE') process.exit(0); throw e; });

try {
  const bvh = loadBvh(file, { float32Tracks });
  for (const w of bvh.warnings) process.stderr.write(`bvh_pose.mjs: warning: ${file}: ${w}\n`);
  if (info) {
    process.stdout.write(JSON.stringify({
      file, frames: bvh.frameCount, headerFrames: bvh.headerFrames, frameTime: bvh.frameTime,
      nodes: bvh.nodes, warnings: bvh.warnings,
    }) + '\n');
  } else {
    let list;
    if (spread) {
      const F = bvh.frameCount;
      list = [...new Set(Array.from({ length: Math.min(spread, F) }, (_, k) =>
        (spread === 1 ? 0 : Math.round((k * (F - 1)) / (Math.min(spread, F) - 1)))))];
    } else if (frames) list = frames.filter((_, k) => k % stride === 0);
    else if (all || stride > 1) { list = []; for (let f = 0; f < bvh.frameCount; f += stride) list.push(f); }
    else list = [0];
    for (const f of list) if (f >= bvh.frameCount) throw new Error(`frame ${f} out of range (file has ${bvh.frameCount} frames)`);
    // Written frame by frame: --all-frames on a long take is tens of MB.
    process.stdout.write('[');
    list.forEach((f, k) => {
      const nodes = bvh.poseFrame(f);
      process.stdout.write((k ? ',' : '') + JSON.stringify({ frame: f, time: f * bvh.frameTime, nodes }));
    });
    process.stdout.write(']\n');
  }
} catch (e) {
  process.stderr.write(`bvh_pose.mjs: error: ${e && e.stack ? e.stack : e}\n`);
  process.exit(1);
}
