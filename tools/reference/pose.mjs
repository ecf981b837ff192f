#!/usr/bin/env node
// Usage:
//   node tools/reference/pose.mjs FILE [--clip INDEX] (--time SECONDS | --times t1,t2,...)
//        [--loop] [--raw-rotations] [--diag]
// Prints one JSON object (--time) or a JSON array of them (--times) to stdout.
// Without --clip (or with a file that has no animations) the static pose is printed, "clip": null.
// --loop       : wrap t into [0, D), D = max key time over the clip's channels (see README).
// --raw-rotations : do not normalise non-unit quaternions (see lib/reference.mjs, correction 3).
// --diag       : print diagnostics (three.js-vs-spec skinning difference, skinned mesh node
//                world transforms, timings) as JSON to stderr.
import { loadAsset, pose, clipDuration, wrapTime, isIdentity } from './lib/reference.mjs';

function usage(msg) {
  if (msg) process.stderr.write(`pose.mjs: ${msg}\n`);
  process.stderr.write('usage: node pose.mjs FILE [--clip INDEX] (--time SECONDS | --times t1,t2,...) [--loop] [--raw-rotations] [--diag]\n');
  process.exit(2);
}

function parseNumber(s, what) {
  const v = Number(s);
  if (s === undefined || s === '' || !Number.isFinite(v)) usage(`bad ${what}: ${s}`);
  return v;
}

const args = process.argv.slice(2);
let file = null, clip = null, times = null, single = true, loop = false, raw = false, diag = false;
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  if (a === '--clip') clip = parseNumber(args[++i], 'clip index');
  else if (a === '--time') { times = [parseNumber(args[++i], 'time')]; single = true; }
  else if (a === '--times') {
    const s = args[++i];
    if (s === undefined) usage('--times needs a list');
    times = s.split(',').map((x) => parseNumber(x.trim(), 'time'));
    single = false;
  } else if (a === '--loop') loop = true;
  else if (a === '--raw-rotations') raw = true;
  else if (a === '--diag') diag = true;
  else if (a === '-h' || a === '--help') usage();
  else if (a.startsWith('--')) usage(`unknown option ${a}`);
  else if (file === null) file = a;
  else usage(`unexpected argument ${a}`);
}
if (file === null) usage('missing FILE');
if (times === null) times = [0];
if (clip !== null && !Number.isInteger(clip)) usage('clip index must be an integer');

try {
  const t0 = performance.now();
  const asset = await loadAsset(file, { normalizeRotations: !raw });
  const t1 = performance.now();
  const nAnim = asset.gltf.animations.length;
  if (clip !== null && (clip < 0 || clip >= nAnim)) {
    throw new Error(`--clip ${clip} out of range (file has ${nAnim} animations)`);
  }
  const d = diag ? {} : null;
  const results = times.map((t) => {
    let sampleT = t;
    if (loop && clip !== null) sampleT = wrapTime(t, clipDuration(asset, clip));
    const r = pose(asset, clip, sampleT, { diag: d });
    r.time = t;
    if (loop && clip !== null) r.sampleTime = sampleT;
    return r;
  });
  const t2 = performance.now();
  process.stdout.write(JSON.stringify(single ? results[0] : results) + '\n');
  if (diag) {
    const skinnedMeshNodes = asset.json.nodes
      .map((n, i) => ({ n, i }))
      .filter(({ n }) => n.skin !== undefined && n.mesh !== undefined)
      .map(({ i }) => ({
        node: i,
        name: asset.json.nodes[i].name ?? null,
        worldIsIdentity: isIdentity(results[0].nodes[i].world),
        world: results[0].nodes[i].world,
      }));
    d.skinnedMeshNodes = skinnedMeshNodes;
    d.clipDuration = clip !== null ? clipDuration(asset, clip) : null;
    d.loadMs = +(t1 - t0).toFixed(1);
    d.poseMsEach = +((t2 - t1) / times.length).toFixed(1);
    process.stderr.write(JSON.stringify(d) + '\n');
  }
} catch (e) {
  process.stderr.write(`pose.mjs: error: ${e && e.stack ? e.stack : e}\n`);
  process.exit(1);
}
