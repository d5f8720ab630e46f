// Shared by the reader checks (check_gltf.mjs, check_obj.mjs, check_vrml.mjs):
// argument parsing, loading the npm packages with a clear message when
// `npm ci` has not been run, and counting what three.js loaded.
import fs from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

export const repoRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

export function fail(tool, message) {
  console.error(`${tool}: FAIL: ${message}`);
  process.exit(1);
}

// The file's bytes (or its text, given an encoding); a failure names the file.
export function readInput(tool, file, encoding = undefined) {
  try {
    return fs.readFileSync(file, encoding);
  } catch (e) {
    fail(tool, `cannot read ${file}: ${e.message}`);
  }
}

// Imports an npm package installed by `npm ci` (package.json at the repo
// root). A missing package fails the check: CI installs them, and a check
// that silently skips would hide a broken setup.
export async function importPackage(tool, specifier) {
  try {
    return await import(specifier);
  } catch (e) {
    if (e && (e.code === 'ERR_MODULE_NOT_FOUND' || e.code === 'MODULE_NOT_FOUND')) {
      fail(tool, `cannot load the npm package '${specifier}' (${e.message.split('\n')[0]}).\n` +
        `  The reader checks need the packages pinned in ${path.join(repoRoot, 'package.json')}:\n` +
        `  run 'npm ci' in ${repoRoot} (CI does this in .ci/setup).`);
    }
    throw e;
  }
}

// three.js's FileLoader (used for buffers given by URI, data: URIs included)
// reports progress with the browser's ProgressEvent, which Node lacks. Only
// its three fields are read.
export function installBrowserShims() {
  if (typeof globalThis.ProgressEvent === 'undefined') {
    globalThis.ProgressEvent = class ProgressEvent extends Event {
      constructor(type, { lengthComputable = false, loaded = 0, total = 0 } = {}) {
        super(type);
        this.lengthComputable = lengthComputable;
        this.loaded = loaded;
        this.total = total;
      }
    };
  }
}

// FILE [--vertices N] [--triangles N] [--objects N] [--normals]
export function parseArgs(tool, argv) {
  const args = { file: null, vertices: null, triangles: null, objects: null, normals: false, transparent: null,
    doubleSided: false, zUp: false, isovalues: null };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const number = () => {
      const v = argv[++i];
      if (v === undefined || !/^\d+$/.test(v)) fail(tool, `${a} needs a non-negative integer`);
      return Number(v);
    };
    if (a === '--vertices') args.vertices = number();
    else if (a === '--triangles') args.triangles = number();
    else if (a === '--objects') args.objects = number();
    else if (a === '--normals') args.normals = true;
    else if (a === '--transparent') args.transparent = number();
    else if (a === '--double-sided') args.doubleSided = true;
    else if (a === '--z-up') args.zUp = true;
    else if (a === '--isovalues') {
      const v = argv[++i];
      if (v === undefined || !v.split(',').every((x) => Number.isFinite(Number(x)))) {
        fail(tool, `${a} needs comma-separated numbers`);
      }
      args.isovalues = v.split(',').map(Number);
    }
    else if (a.startsWith('--')) fail(tool, `unknown option ${a}`);
    else if (args.file === null) args.file = a;
    else fail(tool, `unexpected argument ${a}`);
  }
  if (args.file === null) {
    fail(tool, 'usage: FILE [--vertices N] [--triangles N] [--objects N] [--normals] [--transparent N] ' +
      '[--double-sided] [--z-up] [--isovalues C,C,...]');
  }
  return args;
}

// Counts the meshes of a loaded three.js object. Indexed geometry: vertices
// = position.count, triangles = index.count / 3. Non-indexed geometry (what
// OBJLoader and VRMLLoader may build: three corners per triangle):
// triangles = position.count / 3, vertices = the distinct positions (the
// vertices of an isosurface lie on distinct grid edges, so they differ).
export function countMeshes(root) {
  const result = { objects: 0, vertices: 0, triangles: 0, withNormals: 0, maxNormalError: 0, names: [],
    transparent: 0, doubleSided: 0, opacities: [], isovalues: [] };
  root.traverse((node) => {
    if (!node.isMesh) return;
    const g = node.geometry;
    const pos = g.getAttribute('position');
    if (!pos) return;
    result.objects += 1;
    result.names.push(node.name);
    // Materials as the loader built them: see-through (transparent, opacity
    // below 1) and double-sided (THREE.DoubleSide is 2).
    if (node.userData && node.userData.isovalue !== undefined) result.isovalues.push(node.userData.isovalue);
    const m = Array.isArray(node.material) ? node.material[0] : node.material;
    if (m) {
      if (m.transparent && m.opacity < 1) result.transparent += 1;
      if (m.side === 2) result.doubleSided += 1;
      result.opacities.push(Number(m.opacity.toFixed(3)));
    }
    if (g.index) {
      result.vertices += pos.count;
      result.triangles += g.index.count / 3;
    } else {
      result.triangles += pos.count / 3;
      const seen = new Set();
      for (let i = 0; i < pos.count; ++i) seen.add(`${pos.getX(i)} ${pos.getY(i)} ${pos.getZ(i)}`);
      result.vertices += seen.size;
    }
    const n = g.getAttribute('normal');
    if (n) {
      result.withNormals += 1;
      for (let i = 0; i < n.count; ++i) {
        const len = Math.hypot(n.getX(i), n.getY(i), n.getZ(i));
        result.maxNormalError = Math.max(result.maxNormalError, Math.abs(len - 1));
      }
    }
  });
  return result;
}

// Compares the counts with the expectations given on the command line;
// prints one line and exits 1 on a mismatch.
export function checkCounts(tool, label, args, got, { normalsFromFile = true } = {}) {
  const problems = [];
  const expect = (what, want, have) => {
    if (want !== null && want !== have) problems.push(`${what}: expected ${want}, got ${have}`);
  };
  expect('objects', args.objects, got.objects);
  expect('vertices', args.vertices, got.vertices);
  expect('triangles', args.triangles, got.triangles);
  expect('see-through objects', args.transparent, got.transparent);
  if (args.isovalues !== null && got.isovalues.join(',') !== args.isovalues.join(',')) {
    problems.push(`isovalues (userData): expected [${args.isovalues}], got [${got.isovalues}]`);
  }
  if (args.doubleSided && got.doubleSided !== got.objects) {
    problems.push(`double-sided: ${got.doubleSided} of ${got.objects} materials`);
  }
  if (normalsFromFile && args.normals) {
    if (got.withNormals !== got.objects) problems.push(`normals: ${got.withNormals} of ${got.objects} meshes have them`);
    if (got.maxNormalError > 1e-6) problems.push(`normals: length off 1 by up to ${got.maxNormalError}`);
  }
  console.log(`${tool}: ${label}: ${got.objects} object(s) [${got.names.join(', ')}], ` +
    `${got.vertices} vertices, ${got.triangles} triangles` +
    (got.withNormals ? `, normals (max |len-1| ${got.maxNormalError.toExponential(2)})` : '') +
    (got.opacities.length ? `, opacities [${got.opacities.join(', ')}], ${got.doubleSided} double-sided` : '') +
    (got.isovalues.length ? `, isovalues [${got.isovalues.join(', ')}]` : ''));
  if (problems.length) fail(tool, `${label}: ${problems.join('; ')}`);
}
