#!/usr/bin/env node
// Checks a binary STL with three.js's STLLoader (STLLoader.parse on the bytes):
// the triangle count must be the one given, the corners must be as many
// distinct positions as the decoded mesh has vertices (one per crossed edge),
// every facet normal must be the unit normal of its corners by the right-hand
// rule (or zero for a triangle of zero area), and no directed edge may occur
// twice (the surface is an oriented 2-manifold, so its STL is consistently wound).
// Usage: node check_stl.mjs FILE.stl --vertices N --triangles N [--objects N]
import path from 'node:path';
import { parseArgs, importPackage, fail, readInput } from './common.mjs';

const TOOL = 'check_stl';
const args = parseArgs(TOOL, process.argv.slice(2));
const { STLLoader } = await importPackage(TOOL, 'three/addons/loaders/STLLoader.js');
const THREE = await importPackage(TOOL, 'three');

const bytes = readInput(TOOL, args.file);
const head = bytes.subarray(0, 5).toString('latin1');
if (head === 'solid') fail(TOOL, 'a binary STL header must not start with "solid" (readers take it for ASCII)');
let geometry;
try {
  geometry = new STLLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
} catch (e) {
  fail(TOOL, `three.js STLLoader: ${e.message}`);
}
const pos = geometry.getAttribute('position');
const nrm = geometry.getAttribute('normal');
if (!pos || !nrm) fail(TOOL, 'STLLoader gave no position or normal attribute');
const triangles = pos.count / 3;
if (args.triangles !== null && triangles !== args.triangles) {
  fail(TOOL, `${triangles} triangles, expected ${args.triangles}`);
}
const key = (i) => `${pos.getX(i)},${pos.getY(i)},${pos.getZ(i)}`;
const ids = new Map();
const id = (i) => {
  const k = key(i);
  let v = ids.get(k);
  if (v === undefined) ids.set(k, (v = ids.size));
  return v;
};
const directed = new Set();
let zero = 0;
for (let t = 0; t < triangles; ++t) {
  const c = [0, 1, 2].map((k) => id(3 * t + k));
  for (let k = 0; k < 3; ++k) {
    const e = `${c[k]}>${c[(k + 1) % 3]}`;
    if (directed.has(e)) fail(TOOL, `triangle ${t}: its edge ${e} is in another triangle with the same direction`);
    directed.add(e);
  }
  const p = [0, 1, 2].map((k) => new THREE.Vector3(pos.getX(3 * t + k), pos.getY(3 * t + k), pos.getZ(3 * t + k)));
  const n = new THREE.Vector3().crossVectors(p[1].clone().sub(p[0]), p[2].clone().sub(p[0]));
  const stored = new THREE.Vector3(nrm.getX(3 * t), nrm.getY(3 * t), nrm.getZ(3 * t));
  if (n.length() === 0) {
    ++zero;
    if (stored.length() !== 0) fail(TOOL, `triangle ${t} has zero area but normal ${stored.toArray()}`);
    continue;
  }
  n.normalize();
  if (stored.distanceTo(n) > 1e-5) fail(TOOL, `triangle ${t}: normal ${stored.toArray()}, its corners give ${n.toArray()}`);
}
if (args.vertices !== null && ids.size !== args.vertices) {
  fail(TOOL, `${ids.size} distinct corner positions, expected ${args.vertices} vertices`);
}
console.log(`${TOOL}: OK ${path.basename(args.file)}: three.js r${THREE.REVISION} STLLoader, ${triangles} triangles, ` +
  `${ids.size} distinct corners, ${zero} of zero area, consistently wound`);
