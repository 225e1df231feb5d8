// Loads `troupe export`'s GLB and BVH with three.js's GLTFLoader and BVHLoader in headless Chromium
// and checks them against the motion file they came from: one skinned skeleton per dancer, under
// its own node, one clip of the right duration, 24 BVH joints keyed once per frame at 1 / fps, and
// the joints' world positions, as three.js plays the clips, equal to the motion's FK joints within
// 1 mm.
// Usage: node three_loaders_test.mjs --troupe BIN --work DIR
// Exits 77 (ctest's SKIP_RETURN_CODE) when Chromium is not installed.
import { execFileSync } from 'node:child_process';
import { readdirSync, readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { check, collectErrors, parseArgs, requireFromWeb, runTest, webDir, withChromium } from '../common/chromium.mjs';
import { readNpz } from './read_npz.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const TOLERANCE_M = 1e-3;
// SMPL's joints in SMPL's order, the names docs/exports.md promises in both files.
const SMPL_JOINTS = [
  'pelvis', 'left_hip', 'right_hip', 'spine1', 'left_knee', 'right_knee', 'spine2', 'left_ankle',
  'right_ankle', 'spine3', 'left_foot', 'right_foot', 'neck', 'left_collar', 'right_collar', 'head',
  'left_shoulder', 'right_shoulder', 'left_elbow', 'right_elbow', 'left_wrist', 'right_wrist', 'left_hand',
  'right_hand'];

// A Troupe-Synth sequence (3 dancers, 5 s at 30 fps), exported as a user would: `--to all` also
// writes the group motion file with its FK joints. Synth dances turn every joint about all three
// axes, so a wrong rotation order or sign in a writer moves joints by centimetres.
function exportMotion(args) {
  rmSync(args.work, { recursive: true, force: true });
  const dataset = path.join(args.work, 'synth');
  const out = path.join(args.work, 'export');
  const troupe = (...command) =>
    execFileSync(args.troupe, ['--quiet', '--threads', '1', ...command], { stdio: 'inherit' });
  troupe('synth', '--out', dataset, '--sequences', '1', '--dancers', '3', '--seconds', '5', '--sample-rate', '8000');
  const [sequence] = readdirSync(path.join(dataset, 'motions_smpl'));
  troupe('export', path.join(dataset, 'motions_smpl', sequence), '--to', 'all', '--out', out);
  return path.join(out, path.basename(sequence, '.pkl'));
}

// The motion's joints (C, T, 24) as [x, y, z] in the exports' Y-up frame. motion.npz is Z-up, and
// Z-up (x, y, z) is Y-up (x, z, -y) (docs/exports.md, "Axes and units").
function expectedMotion(file) {
  const { joints, fps } = readNpz(file, ['joints', 'fps']);
  const [dancers, frames, count] = joints.shape;
  const at = (c, t, j) => {
    const i = ((c * frames + t) * count + j) * 3;
    return [joints.data[i], joints.data[i + 2], -joints.data[i + 1]];
  };
  const yup = Array.from({ length: dancers }, (_, c) =>
    Array.from({ length: frames }, (_, t) => Array.from({ length: count }, (_, j) => at(c, t, j))));
  return { dancers, frames, fps: fps.data[0], joints: yup };
}

// Largest coordinate difference between found[t][j] and expected[t][order[j]].
function largestError(found, expected, order) {
  let error = 0;
  found.forEach((frame, t) => frame.forEach((point, j) => point.forEach((value, k) => {
    error = Math.max(error, Math.abs(value - expected[t][order[j]][k]));
  })));
  return error;
}

function bundlePage() {
  const { buildSync } = requireFromWeb('esbuild');
  const result = buildSync({
    entryPoints: [path.join(here, 'three_loaders_page.js')],
    bundle: true,
    format: 'iife',
    write: false,
    nodePaths: [path.join(webDir, 'node_modules')],  // three.js as the viewer pins it
  });
  return result.outputFiles[0].text;
}

async function checkGlb(page, file, motion, times) {
  const glb = await page.evaluate(([base64, t]) => window.readGlb(base64, t),
    [readFileSync(file).toString('base64'), times]);
  const names = glb.meshes.map((mesh) => mesh.name).sort();
  const dancerNames = Array.from({ length: motion.dancers }, (_, c) => `dancer${c}_body`);
  check(JSON.stringify(names) === JSON.stringify(dancerNames) && glb.skeletons === motion.dancers,
    `GLB: ${motion.dancers} skinned meshes with their own skeletons (${names.join(', ')}; ${glb.skeletons} skeletons)`);
  // glTF keys frame t at t / fps, so the last key, and the clip's end, is at (T - 1) / fps.
  const duration = (motion.frames - 1) / motion.fps;
  check(glb.clips.length === 1 && glb.clips[0].name === 'dance' && Math.abs(glb.clips[0].duration - duration) < 1e-5,
    `GLB: one clip "dance" lasting (T - 1) / fps = ${duration.toFixed(4)} s ` +
    `(${glb.clips.map((clip) => `"${clip.name}" ${clip.duration.toFixed(4)} s`).join(', ')})`);
  for (const mesh of glb.meshes) {
    const c = Number(/^dancer(\d+)_body$/.exec(mesh.name)[1]);
    const bones = SMPL_JOINTS.map((joint) => `dancer${c}_${joint}`);
    check(JSON.stringify(mesh.bones) === JSON.stringify(bones),
      `GLB: ${mesh.name}'s skeleton is SMPL's 24 joints, in order`);
    check(mesh.skeletonParent === `dancer${c}` && glb.sceneRoots.includes(`dancer${c}`),
      `GLB: dancer ${c}'s skeleton hangs from its own scene root node "dancer${c}" (${mesh.skeletonParent})`);
    const error = largestError(mesh.joints, motion.joints[c], SMPL_JOINTS.map((_, j) => j));
    check(error <= TOLERANCE_M,
      `GLB: dancer ${c}'s joints as three.js plays them match motion.npz (${error.toExponential(2)} m)`);
  }
}

async function checkBvh(page, file, motion, c, times) {
  const bvh = await page.evaluate(([text, t]) => window.readBvh(text, t), [readFileSync(file, 'utf8'), times]);
  const name = path.basename(file);
  check([...bvh.joints].sort().join() === [...SMPL_JOINTS].sort().join(),
    `${name}: 24 joints with SMPL's names (and ${bvh.bones - bvh.joints.length} End Sites)`);
  const keys = bvh.clip.tracks.map((track) => track.times.length);
  check(keys.length === 48 && keys.every((n) => n === motion.frames),
    `${name}: a position and a rotation track per joint, ${motion.frames} keys each (${keys.length} tracks)`);
  const frameTime = bvh.clip.tracks[0].times[1] - bvh.clip.tracks[0].times[0];
  const duration = (motion.frames - 1) / motion.fps;  // keys at t / fps, as in the GLB
  check(Math.abs(frameTime - 1 / motion.fps) < 1e-6 && Math.abs(bvh.clip.duration - duration) < 1e-5,
    `${name}: frame time 1 / fps (${frameTime.toFixed(6)} s), clip ${bvh.clip.duration.toFixed(4)} s`);
  const order = bvh.joints.map((joint) => SMPL_JOINTS.indexOf(joint));
  const error = largestError(bvh.positions, motion.joints[c], order);
  check(error <= TOLERANCE_M,
    `${name}: joints as three.js plays the clip match motion.npz (${error.toExponential(2)} m)`);
}

async function main() {
  const args = parseArgs(process.argv.slice(2), ['troupe', 'work']);
  return withChromium([], async (browser) => {
    const files = exportMotion(args);  // FILES.npz, FILES.glb, FILES_dancer<c>.bvh
    const motion = expectedMotion(`${files}.npz`);
    check(motion.dancers === 3 && motion.frames === 150 && motion.fps === 30,
      `the motion file holds what synth was asked for: 3 dancers, 150 frames at 30 fps ` +
      `(${motion.dancers}, ${motion.frames}, ${motion.fps})`);
    const times = Array.from({ length: motion.frames }, (_, t) => t / motion.fps);  // every frame
    const page = await browser.newPage();
    const errors = collectErrors(page);
    await page.addScriptTag({ content: bundlePage() });
    await checkGlb(page, `${files}.glb`, motion, times);
    for (let c = 0; c < motion.dancers; ++c) await checkBvh(page, `${files}_dancer${c}.bvh`, motion, c, times);
    check(errors.length === 0, `no page errors (${errors.join('; ')})`);
    await page.close();
  });
}

runTest(main);
