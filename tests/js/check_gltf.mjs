#!/usr/bin/env node
// Checks a .glb or .gltf with two third-party readers:
//  1. the Khronos glTF-Validator (npm gltf-validator, validateBytes): fails
//     on any error or warning and prints every message it reports;
//  2. three.js's GLTFLoader (GLTFLoader.parse under Node), whose meshes must
//     have the vertex and triangle counts given on the command line.
// Usage: node check_gltf.mjs FILE.glb|FILE.gltf [--vertices N] [--triangles N]
//        [--objects N] [--normals] [--transparent N] [--double-sided] [--z-up]
//        [--isovalues C,C,...]
// --transparent N: N meshes have a see-through material; --double-sided:
// every material is; --z-up: the scene's nodes turn world +z into +Y;
// --isovalues: the meshes' userData.isovalue (from the nodes' extras), in order.
// External buffers (NAME.bin) are read from FILE's folder.
import fs from 'node:fs';
import path from 'node:path';
import { parseArgs, importPackage, installBrowserShims, countMeshes, checkCounts, fail, readInput } from './common.mjs';

const TOOL = 'check_gltf';
const args = parseArgs(TOOL, process.argv.slice(2));
const validator = (await importPackage(TOOL, 'gltf-validator')).default;
const { GLTFLoader } = await importPackage(TOOL, 'three/addons/loaders/GLTFLoader.js');
const THREE = await importPackage(TOOL, 'three');

const file = path.resolve(args.file);
const dir = path.dirname(file);
const bytes = readInput(TOOL, file);
const isGlb = file.toLowerCase().endsWith('.glb');
const readExternal = (uri) => fs.readFileSync(path.join(dir, decodeURIComponent(uri)));

// ---- 1. Khronos glTF-Validator ----------------------------------------------------
const report = await validator.validateBytes(new Uint8Array(bytes), {
  uri: path.basename(file),
  format: isGlb ? 'glb' : 'gltf',
  maxIssues: 0,  // no limit
  externalResourceFunction: (uri) =>
    new Promise((resolve, reject) => {
      try {
        resolve(new Uint8Array(readExternal(uri)));
      } catch (e) {
        reject(e.toString());
      }
    }),
});
const issues = report.issues;
console.log(`${TOOL}: glTF-Validator ${validator.version()}: ${issues.numErrors} errors, ` +
  `${issues.numWarnings} warnings, ${issues.numInfos} infos, ${issues.numHints} hints; ` +
  `${report.info ? `${report.info.drawCallCount} draw calls, ${report.info.totalVertexCount} vertices, ` +
  `${report.info.totalTriangleCount} triangles` : 'no info'}`);
const severity = ['error', 'warning', 'info', 'hint'];
for (const m of issues.messages) {
  console.log(`  ${severity[m.severity] ?? m.severity} ${m.code}${m.pointer ? ` at ${m.pointer}` : ''}: ${m.message}`);
}
if (issues.numErrors !== 0 || issues.numWarnings !== 0) {
  fail(TOOL, `glTF-Validator reports ${issues.numErrors} errors and ${issues.numWarnings} warnings (listed above)`);
}
if (report.info) {
  // The validator's own counts are a second opinion on the file's content.
  const problems = [];
  if (args.vertices !== null && report.info.totalVertexCount !== args.vertices) {
    problems.push(`vertices ${report.info.totalVertexCount}, expected ${args.vertices}`);
  }
  if (args.triangles !== null && report.info.totalTriangleCount !== args.triangles) {
    problems.push(`triangles ${report.info.totalTriangleCount}, expected ${args.triangles}`);
  }
  if (problems.length) fail(TOOL, `glTF-Validator info: ${problems.join('; ')}`);
}

// ---- 2. three.js GLTFLoader --------------------------------------------------------
// Node's fetch() has no file: URLs, so external buffers are handed to the
// loader as data: URLs (which it fetches like any other).
installBrowserShims();
const manager = new THREE.LoadingManager();
manager.setURLModifier((url) => {
  if (url.startsWith('data:')) return url;
  return `data:application/octet-stream;base64,${readExternal(path.relative(dir, url)).toString('base64')}`;
});
const loader = new GLTFLoader(manager);
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => loader.parse(data, dir + path.sep, resolve, reject))
  .catch((e) => fail(TOOL, `three.js GLTFLoader: ${e && e.message ? e.message : e}`));
checkCounts(TOOL, `three.js r${THREE.REVISION} GLTFLoader`, args, countMeshes(gltf.scene));
if (args.zUp) {
  // --z-up: the scene shows world +z as +Y and world +y as +Z, and world x
  // as -X: the box of the meshes in the scene against that of the accessors.
  const local = new THREE.Box3();
  gltf.scene.traverse((node) => {
    if (!node.isMesh) return;
    node.geometry.computeBoundingBox();
    local.union(node.geometry.boundingBox);
  });
  gltf.scene.updateMatrixWorld(true);
  const world = new THREE.Box3().setFromObject(gltf.scene);
  const want = [[-local.max.x, -local.min.x], [local.min.z, local.max.z], [local.min.y, local.max.y]];
  const have = [[world.min.x, world.max.x], [world.min.y, world.max.y], [world.min.z, world.max.z]];
  const tol = 1e-4 * Math.max(1, ...want.flat().map(Math.abs));
  const off = want.flatMap((w, a) => w.map((v, k) => Math.abs(v - have[a][k])));
  if (Math.max(...off) > tol) {
    fail(TOOL, `--z-up: scene box ${JSON.stringify(have)}, expected ${JSON.stringify(want)} from the accessors`);
  }
  console.log(`${TOOL}: z-up: scene X, Y, Z span world -x, z, y (${have.map((r) => r.map((v) => v.toFixed(1)).join('..')).join(', ')})`);
}
console.log(`${TOOL}: OK ${path.basename(file)}`);
