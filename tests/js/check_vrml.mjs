#!/usr/bin/env node
// Checks a VRML97 file with three.js's VRMLLoader (VRMLLoader.parse on the
// text; its parser is the chevrotain build bundled in three/examples/jsm/libs,
// so no other package is needed): the objects, vertices and triangles must
// be those given on the command line (count semantics: common.mjs countMeshes).
// Usage: node check_vrml.mjs FILE.wrl [--vertices N] [--triangles N] [--objects N] [--normals]
import path from 'node:path';
import { parseArgs, importPackage, countMeshes, checkCounts, fail, readInput } from './common.mjs';

const TOOL = 'check_vrml';
const args = parseArgs(TOOL, process.argv.slice(2));
const { VRMLLoader } = await importPackage(TOOL, 'three/addons/loaders/VRMLLoader.js');
const THREE = await importPackage(TOOL, 'three');

const text = readInput(TOOL, args.file, 'utf8');
let scene;
try {
  scene = new VRMLLoader().parse(text, path.dirname(path.resolve(args.file)) + path.sep);
} catch (e) {
  fail(TOOL, `three.js VRMLLoader: ${e.message}`);
}
checkCounts(TOOL, `three.js r${THREE.REVISION} VRMLLoader`, args, countMeshes(scene));
console.log(`${TOOL}: OK ${path.basename(args.file)}`);
