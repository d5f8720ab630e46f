#!/usr/bin/env node
// The reader checks must be able to fail: converts an .isc file, breaks the
// outputs in known ways and expects check_gltf.mjs, check_obj.mjs,
// check_vrml.mjs, check_stl.mjs and check_vtk.mjs to reject each (and to accept the unbroken files).
// Usage: node selftest.mjs --bin BUILD/bin IN.isc WORK_DIR
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const TOOL = 'selftest';
const here = path.dirname(fileURLToPath(import.meta.url));
const argv = process.argv.slice(2);
const b = argv.indexOf('--bin');
if (b < 0 || argv.length !== 4) {
  console.error(`${TOOL}: usage: --bin BUILD/bin IN.isc WORK_DIR`);
  process.exit(1);
}
const bin = argv[b + 1];
const [input, work] = argv.filter((_, i) => i !== b && i !== b + 1);
fs.mkdirSync(work, { recursive: true });
let failures = 0;

const run = (cmd, args) => spawnSync(cmd, args, { encoding: 'utf8' });
const convert = (tool, out) => {
  const r = run(path.join(bin, tool), [input, out, '--force', '--quiet']);
  if (r.status !== 0) {
    console.error(`${TOOL}: ${tool} exited ${r.status}: ${r.stderr}`);
    process.exit(1);
  }
};
const check = (name, script, args, wantOk, wantText) => {
  const r = run(process.execPath, [path.join(here, script), ...args]);
  const text = r.stdout + r.stderr;
  const ok = r.status === 0;
  const good = ok === wantOk && (!wantText || text.includes(wantText));
  console.log(`${TOOL}: ${good ? 'ok' : 'WRONG'}: ${name}: ${script} ${ok ? 'accepted' : 'rejected'} it`);
  if (!good) {
    console.log(text.replace(/^/gm, '    '));
    failures += 1;
  }
};

const gltf = path.join(work, 'self.gltf');
convert('isc2gltf', gltf);
const model = JSON.parse(fs.readFileSync(gltf, 'utf8'));
const tris = model.accessors[model.meshes[0].primitives[0].indices].count / 3;
check('good .gltf', 'check_gltf.mjs', [gltf, '--triangles', String(tris)], true);
check('wrong triangle count', 'check_gltf.mjs', [gltf, '--triangles', String(tris + 1)], false);
check('good .gltf: materials', 'check_gltf.mjs', [gltf, '--transparent', '0', '--double-sided'], true);
check('see-through count', 'check_gltf.mjs', [gltf, '--transparent', '1'], false, 'see-through objects');
check('no z-up root node', 'check_gltf.mjs', [gltf, '--z-up'], false, '--z-up');
model.materials[0].doubleSided = false;
fs.writeFileSync(path.join(work, 'self_onesided.gltf'), JSON.stringify(model));
check('single-sided material', 'check_gltf.mjs', [path.join(work, 'self_onesided.gltf'), '--double-sided'], false,
  'double-sided');
model.materials[0].doubleSided = true;
model.accessors[0].max[0] += 1;  // bounds no longer those of the data
fs.writeFileSync(path.join(work, 'self_badmax.gltf'), JSON.stringify(model));
check('POSITION max off', 'check_gltf.mjs', [path.join(work, 'self_badmax.gltf')], false, 'ACCESSOR_MAX_MISMATCH');
model.accessors[0].max[0] -= 1;
delete model.bufferViews[0].target;  // the validator only hints at this
model.asset.generator = 42;          // type error
fs.writeFileSync(path.join(work, 'self_badtype.gltf'), JSON.stringify(model));
check('asset.generator not a string', 'check_gltf.mjs', [path.join(work, 'self_badtype.gltf')], false, 'TYPE_MISMATCH');

const obj = path.join(work, 'self.obj');
convert('isc2obj', obj);
const objTris = fs.readFileSync(obj, 'utf8').split('\n').filter((l) => l.startsWith('f ')).length;
check('good .obj', 'check_obj.mjs', [obj, '--triangles', String(objTris), '--objects', '1'], true);
check('wrong triangle count', 'check_obj.mjs', [obj, '--triangles', String(objTris - 1)], false);

const wrl = path.join(work, 'self.wrl');
convert('isc2vrml', wrl);
check('good .wrl', 'check_vrml.mjs', [wrl, '--triangles', String(objTris), '--objects', '1'], true);
const text = fs.readFileSync(wrl, 'utf8');
fs.writeFileSync(path.join(work, 'self_cut.wrl'), text.slice(0, Math.floor(text.length / 2)));
check('truncated .wrl', 'check_vrml.mjs', [path.join(work, 'self_cut.wrl'), '--triangles', String(objTris)], false);

const stl = path.join(work, 'self.stl');
convert('isc2stl', stl);
const stlBytes = fs.readFileSync(stl);
const stlTris = stlBytes.readUInt32LE(80);
check('good .stl', 'check_stl.mjs', [stl, '--triangles', String(stlTris)], true);
check('wrong triangle count', 'check_stl.mjs', [stl, '--triangles', String(stlTris + 1)], false);
check('wrong vertex count', 'check_stl.mjs', [stl, '--vertices', '1'], false, 'distinct corner positions');
const variant = (name, edit, source = stlBytes) => {
  const b = Buffer.from(source);
  edit(b);
  const p = path.join(work, name);
  fs.writeFileSync(p, b);
  return p;
};
check('a flipped triangle', 'check_stl.mjs', [variant('self_flipped.stl', (b) => {
  const r = 84 + 12;  // swap corners 2 and 3 of the first triangle
  const c2 = Buffer.from(b.subarray(r + 12, r + 24));
  b.copy(b, r + 12, r + 24, r + 36);
  c2.copy(b, r + 24);
  for (let k = 0; k < 3; ++k) b.writeFloatLE(-b.readFloatLE(84 + 4 * k), 84 + 4 * k);  // and its normal with it
})], false, 'same direction');
check('a wrong normal', 'check_stl.mjs', [variant('self_normal.stl', (b) => b.writeFloatLE(-b.readFloatLE(84), 84))],
  false, 'normal');
check('"solid" header', 'check_stl.mjs', [variant('self_solid.stl', (b) => b.write('solid', 0, 'latin1'))], false,
  'must not start with "solid"');

const vtk = path.join(work, 'self.vtk');
convert('isc2vtk', vtk);
const vtkBytes = fs.readFileSync(vtk);
const polygons = vtkBytes.indexOf('\nPOLYGONS ') + 1;
const cells = vtkBytes.indexOf('\n', polygons) + 1;  // the first "3 a b c"
const vtkArgs = ['--triangles', String(stlTris), '--objects', '1'];
check('good .vtk', 'check_vtk.mjs', [vtk, ...vtkArgs], true);
check('wrong triangle count', 'check_vtk.mjs', [vtk, '--triangles', String(stlTris - 1)], false, 'triangles');
const vtkVariant = (name, edit) => variant(name, edit, vtkBytes);
check('a flipped triangle', 'check_vtk.mjs', [vtkVariant('self_flipped.vtk', (b) => {
  const a = b.readInt32BE(cells + 8);
  b.writeInt32BE(b.readInt32BE(cells + 12), cells + 8);
  b.writeInt32BE(a, cells + 12);
}), ...vtkArgs], false, 'same direction');
check('an index out of range', 'check_vtk.mjs',
  [vtkVariant('self_index.vtk', (b) => b.writeInt32BE(1 << 30, cells + 4)), ...vtkArgs], false, 'outside');
const surfaces = vtkBytes.indexOf('SCALARS surface int 1\nLOOKUP_TABLE default\n');
const lastSurface = surfaces + 'SCALARS surface int 1\nLOOKUP_TABLE default\n'.length + 4 * (stlTris - 1);
check('a second object', 'check_vtk.mjs', [vtkVariant('self_objects.vtk', (b) => b.writeInt32BE(1, lastSurface)),
  ...vtkArgs], false, 'objects');
check('normals not asked for', 'check_vtk.mjs', [vtk, ...vtkArgs, '--normals'], false, 'no normal');

console.log(`${TOOL}: ${failures === 0 ? 'all checks behave' : `${failures} check(s) misbehave`}`);
process.exit(failures === 0 ? 0 : 1);
