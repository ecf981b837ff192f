#!/usr/bin/env node
// Runs the reference on the real assets and cross-checks it against lib/spec_check.mjs (an
// independent, naive implementation of the spec formulas). Prints one JSON line per asset and
// exits 1 on any failure.   Usage: node tools/reference/check_assets.mjs [DATA_DIR]
import path from 'node:path';
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { loadAsset, pose, clipDuration, wrapTime, isIdentity } from './lib/reference.mjs';
import { makeReader, specPose, mul } from './lib/spec_check.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const dataDir = process.argv[2] || path.resolve(here, '../../../shared/data/gltf');
const ASSETS = [
  'RiggedSimple.gltf', 'RiggedFigure.glb', 'CesiumMan.glb', 'SimpleSkin.gltf', 'Fox.glb',
  'BrainStem.glb', 'BoxAnimated.gltf', 'AnimatedTriangle.gltf',
  'AnimatedMorphCube/AnimatedMorphCube.gltf', 'SimpleMorph/SimpleMorph.gltf',
  'MorphPrimitivesTest/MorphPrimitivesTest.gltf', 'blender/blender_arm_cubic.glb',
  'blender/blender_arm_sampled.glb',
];

function maxAbs(a, b) {
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i] - b[i]));
  return m;
}
function allFinite(r) {
  return r.nodes.every((n) => n.world.every(Number.isFinite)) &&
    r.meshes.every((m) => m.primitives.every((p) => p.positions.every(Number.isFinite)));
}
function extent(r) {
  let m = 0;
  for (const me of r.meshes) for (const p of me.primitives) for (const v of p.positions) m = Math.max(m, Math.abs(v));
  return m || 1;
}

let failed = false;
for (const rel of ASSETS) {
  const file = path.join(dataDir, rel);
  const row = { asset: rel };
  try {
    let t0 = performance.now();
    const asset = await loadAsset(file);
    row.loadMs = +(performance.now() - t0).toFixed(1);
    const reader = makeReader(file);
    const clips = [null, ...asset.gltf.animations.map((_, i) => i)];
    let worst = 0, worstPos = 0, nPoses = 0, poseMs = 0, finite = true;
    for (const clip of clips) {
      const D = clip === null ? 0 : clipDuration(asset, clip);
      const times = clip === null ? [0] : [-0.5, 0, 0.123 * D, 0.37 * D, 0.5 * D + 0.01, 0.81 * D, D, D + 1];
      for (const t of times) {
        t0 = performance.now();
        const r = pose(asset, clip, t);
        poseMs += performance.now() - t0;
        nPoses++;
        finite &&= allFinite(r);
        const s = specPose(reader, clip, t);
        const ext = extent(r);
        // world matrices: absolute difference, scaled by max(1, mesh extent) for translations
        r.nodes.forEach((n, i) => (worst = Math.max(worst, maxAbs(n.world, s.world[i]) / Math.max(1, ext))));
        r.meshes.forEach((m, k) => m.primitives.forEach((p, j) => {
          worstPos = Math.max(worstPos, maxAbs(p.positions, s.meshes[k].primitives[j].positions) / ext);
        }));
      }
      if (clip !== null) {
        // --loop: t = D + x must equal t = x
        const a = pose(asset, clip, wrapTime(D + 0.3 * D, D)), b = pose(asset, clip, 0.3 * D);
        if (maxAbs(a.nodes.flatMap((n) => n.world), b.nodes.flatMap((n) => n.world)) > 1e-12) throw new Error('loop wrap mismatch');
      }
    }
    row.poseMsAvg = +(poseMs / nPoses).toFixed(1);
    row.finite = finite;
    row.maxWorldDiffVsSpecImpl_rel = worst;
    row.maxPosDiffVsSpecImpl_relToExtent = worstPos;

    // Skinned mesh nodes: is their world transform non-identity (rest pose)? If so, applying
    // it (non-spec) would move the mesh: report by how much.
    const rest = pose(asset, null, 0);
    row.skinnedMeshNodes = [];
    for (const m of rest.meshes) {
      const n = asset.json.nodes[m.node];
      if (n.skin === undefined) continue;
      const W = rest.nodes[m.node].world;
      let nonSpecShift = 0, bindVsNodeWorld = 0;
      const reader2 = reader;
      m.primitives.forEach((p, j) => {
        const base = reader2.accessor(asset.json.meshes[n.mesh].primitives[j].attributes.POSITION).data;
        for (let v = 0; v < p.positions.length; v += 3) {
          const x = p.positions[v], y = p.positions[v + 1], z = p.positions[v + 2];
          // what you'd get by (wrongly) also applying the mesh node's world transform
          const wx = W[0] * x + W[4] * y + W[8] * z + W[12], wy = W[1] * x + W[5] * y + W[9] * z + W[13], wz = W[2] * x + W[6] * y + W[10] * z + W[14];
          nonSpecShift = Math.max(nonSpecShift, Math.abs(wx - x), Math.abs(wy - y), Math.abs(wz - z));
          // bind-pose sanity: rest-pose skinned position vs world(mesh node) * p (exact only
          // if the IBMs were exported from this rest pose and morph weights are zero)
          const bx = W[0] * base[v] + W[4] * base[v + 1] + W[8] * base[v + 2] + W[12];
          const by = W[1] * base[v] + W[5] * base[v + 1] + W[9] * base[v + 2] + W[13];
          const bz = W[2] * base[v] + W[6] * base[v + 1] + W[10] * base[v + 2] + W[14];
          bindVsNodeWorld = Math.max(bindVsNodeWorld, Math.abs(bx - x), Math.abs(by - y), Math.abs(bz - z));
        }
      });
      row.skinnedMeshNodes.push({
        node: m.node, name: n.name ?? null, worldIsIdentity: isIdentity(W),
        restPose_maxDist_skinned_vs_worldMeshNodeTimesP: +bindVsNodeWorld.toExponential(3),
        restPose_maxShiftIfMeshNodeTransformWereApplied: +nonSpecShift.toExponential(3),
        extent: +extent(rest).toFixed(4),
      });
    }

    // Wall time of one CLI call (process start + load + one pose + JSON output).
    const clipArg = asset.gltf.animations.length ? ['--clip', '0'] : [];
    t0 = performance.now();
    const cli = spawnSync(process.execPath, [path.join(here, 'pose.mjs'), file, ...clipArg, '--time', '0.5'], { maxBuffer: 1 << 28 });
    row.cliWallMs = +(performance.now() - t0).toFixed(0);
    if (cli.status !== 0) throw new Error('CLI failed: ' + cli.stderr);
    JSON.parse(cli.stdout);

    const ok = finite && worst < 1e-5 && worstPos < 1e-5;
    row.ok = ok;
    failed ||= !ok;
  } catch (e) {
    row.ok = false;
    row.error = String(e && e.stack ? e.stack : e);
    failed = true;
  }
  console.log(JSON.stringify(row));
}
void mul;
process.exit(failed ? 1 : 0);
