#!/usr/bin/env node
// The reader checks must be able to fail: converts an .isc file, breaks the
// outputs in known ways and expects check_gltf.mjs, check_obj.mjs and
// check_vrml.mjs to reject each (and to accept the unbroken files).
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

console.log(`${TOOL}: ${failures === 0 ? 'all checks behave' : `${failures} check(s) misbehave`}`);
process.exit(failures === 0 ? 0 : 1);
