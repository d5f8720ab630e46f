#!/usr/bin/env node
// Checks a VTK legacy POLYDATA file with three.js's VTKLoader (VTKLoader.parse
// on the bytes): the points must be as many as the decoded mesh has vertices,
// all distinct (one per crossed edge), the triangles as many as given, every
// index in range, and no directed edge may occur twice (the surface is an
// oriented 2-manifold, so its polygons are consistently wound). With --normals
// the loader must find unit normals on every point. VTKLoader skips cell data,
// so the CELL_DATA "surface" scalars (the object of each triangle) are read
// here from the file's own lines: one value per triangle, 0, 1, ... in file
// order, as many objects as given.
// Usage: node check_vtk.mjs FILE.vtk --vertices N --triangles N [--objects N] [--normals]
import path from 'node:path';
import { parseArgs, importPackage, fail, readInput } from './common.mjs';

const TOOL = 'check_vtk';
const args = parseArgs(TOOL, process.argv.slice(2));
const { VTKLoader } = await importPackage(TOOL, 'three/addons/loaders/VTKLoader.js');
const THREE = await importPackage(TOOL, 'three');

const bytes = readInput(TOOL, args.file);
const lines = bytes.subarray(0, 4).toString('latin1') === '# vt' ? bytes.toString('latin1').split('\n', 4) : [];
if (lines[0] !== '# vtk DataFile Version 3.0') fail(TOOL, `line 1 is '${lines[0]}', not '# vtk DataFile Version 3.0'`);
if (lines[2] !== 'BINARY' || lines[3] !== 'DATASET POLYDATA') fail(TOOL, `lines 3-4 are not 'BINARY', 'DATASET POLYDATA'`);
let geometry;
try {
  geometry = new VTKLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength), '');
} catch (e) {
  fail(TOOL, `three.js VTKLoader: ${e.message}`);
}
const pos = geometry.getAttribute('position');
const index = geometry.getIndex();
if (!pos || !index) fail(TOOL, 'VTKLoader gave no position attribute or no index');
const triangles = index.count / 3;
if (args.vertices !== null && pos.count !== args.vertices) fail(TOOL, `${pos.count} points, expected ${args.vertices}`);
if (args.triangles !== null && triangles !== args.triangles) fail(TOOL, `${triangles} triangles, expected ${args.triangles}`);
const seen = new Set();
for (let i = 0; i < pos.count; ++i) {
  const k = `${pos.getX(i)},${pos.getY(i)},${pos.getZ(i)}`;
  if (seen.has(k)) fail(TOOL, `point ${i} at ${k} repeats an earlier point`);
  if (![pos.getX(i), pos.getY(i), pos.getZ(i)].every(Number.isFinite)) fail(TOOL, `point ${i} is not finite`);
  seen.add(k);
}
const directed = new Set();
for (let t = 0; t < triangles; ++t) {
  const c = [0, 1, 2].map((k) => index.getX(3 * t + k));
  if (c.some((v) => v < 0 || v >= pos.count)) fail(TOOL, `triangle ${t} names point ${c} outside 0..${pos.count - 1}`);
  if (c[0] === c[1] || c[1] === c[2] || c[0] === c[2]) fail(TOOL, `triangle ${t} repeats a point: ${c}`);
  for (let k = 0; k < 3; ++k) {
    const e = `${c[k]}>${c[(k + 1) % 3]}`;
    if (directed.has(e)) fail(TOOL, `triangle ${t}: its edge ${e} is in another triangle with the same direction`);
    directed.add(e);
  }
}
const nrm = geometry.getAttribute('normal');
if (args.normals) {
  if (!nrm || nrm.count !== pos.count) fail(TOOL, 'no normal on every point (--normals)');
  for (let i = 0; i < nrm.count; ++i) {
    const n = new THREE.Vector3(nrm.getX(i), nrm.getY(i), nrm.getZ(i));
    if (Math.abs(n.length() - 1) > 1e-5) fail(TOOL, `normal ${i} has length ${n.length()}`);
  }
} else if (nrm) {
  fail(TOOL, 'normals found without --normals');
}
// CELL_DATA T / SCALARS surface int 1 / LOOKUP_TABLE default / T big-endian int32.
const text = bytes.toString('latin1');
const head = '\nCELL_DATA ' + triangles + '\nSCALARS surface int 1\nLOOKUP_TABLE default\n';
const at = text.lastIndexOf(head);
if (at < 0) fail(TOOL, `no '${head.trim().split('\n').join(' / ')}' section`);
let objects = 0, previous = -1;
for (let t = 0; t < triangles; ++t) {
  const s = bytes.readInt32BE(at + head.length + 4 * t);
  if (s !== previous && s !== previous + 1) fail(TOOL, `triangle ${t} is in surface ${s} after surface ${previous}`);
  if (s !== previous) ++objects;
  previous = s;
}
if (args.objects !== null && objects !== args.objects) fail(TOOL, `${objects} objects in CELL_DATA, expected ${args.objects}`);
console.log(`${TOOL}: OK ${path.basename(args.file)}: three.js r${THREE.REVISION} VTKLoader, ${pos.count} points, ` +
  `${triangles} triangles, ${objects} object(s), consistently wound${args.normals ? ', unit normals' : ''}`);
