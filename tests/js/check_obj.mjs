#!/usr/bin/env node
// Checks a Wavefront OBJ with three.js's OBJLoader (OBJLoader.parse on the
// text): the objects, vertices and triangles must be those given on the
// command line (count semantics: common.mjs countMeshes).
// Usage: node check_obj.mjs FILE.obj [--vertices N] [--triangles N] [--objects N] [--normals]
import path from 'node:path';
import { parseArgs, importPackage, countMeshes, checkCounts, fail, readInput } from './common.mjs';

const TOOL = 'check_obj';
const args = parseArgs(TOOL, process.argv.slice(2));
const { OBJLoader } = await importPackage(TOOL, 'three/addons/loaders/OBJLoader.js');
const THREE = await importPackage(TOOL, 'three');

const text = readInput(TOOL, args.file, 'utf8');
let group;
try {
  group = new OBJLoader().parse(text);
} catch (e) {
  fail(TOOL, `three.js OBJLoader: ${e.message}`);
}
// OBJLoader computes normals when the file has none, so with --normals the
// check is that they are there and of unit length (vn as written).
checkCounts(TOOL, `three.js r${THREE.REVISION} OBJLoader`, args, countMeshes(group));
console.log(`${TOOL}: OK ${path.basename(args.file)}`);
