#!/usr/bin/env node
// One CTest case of the export checks (tests/converters/CMakeLists.txt):
// converts an .isc file with isc2gltf, isc2obj, isc2vrml, isc2stl or isc2vtk, takes the
// expected counts from the isc tool (see below), and runs the reader check for the
// output's format (check_gltf.mjs, check_obj.mjs, check_vrml.mjs, check_stl.mjs,
// check_vtk.mjs).
// Usage: node export_case.mjs --isc-cli PATH/isc --tool PATH/isc2gltf IN.isc OUT.ext [TOOL OPTIONS...]
// TOOL OPTIONS are passed on (--normals, --scale S, --surface N, --embed);
// --force and --quiet are added.
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const TOOL = 'export_case';
const here = path.dirname(fileURLToPath(import.meta.url));
const fail = (message) => {
  console.error(`${TOOL}: FAIL: ${message}`);
  process.exit(1);
};

const argv = process.argv.slice(2);
let iscCli = null, tool = null;
const rest = [];
for (let i = 0; i < argv.length; ++i) {
  if (argv[i] === '--isc-cli') iscCli = argv[++i];
  else if (argv[i] === '--tool') tool = argv[++i];
  else rest.push(argv[i]);
}
if (!iscCli || !tool || rest.length < 2) {
  fail('usage: --isc-cli PATH --tool PATH IN.isc OUT.ext [TOOL OPTIONS...]');
}
const [input, output, ...toolOptions] = rest;

const run = (cmd, args) => {
  const r = spawnSync(cmd, args, { encoding: 'utf8', maxBuffer: 64 << 20 });
  if (r.error) fail(`cannot run ${cmd}: ${r.error.message}`);
  return r;
};

// Expected counts: the decoded meshes of the surfaces the tool exports, as
// the isc tool's own decoder reports them (`isc decode` summary lines;
// "  NAME (surface I): V vertices, T triangles"; `isc info` lists the stored
// counts, which must agree: spec §11 makes one vertex per crossed edge).
const s = toolOptions.indexOf('--surface');
const surfaceArgs = s >= 0 ? ['--surface', toolOptions[s + 1]] : [];
const info = run(iscCli, ['info', input, '--json']);
if (info.status !== 0) fail(`isc info ${input} exited ${info.status}:\n${info.stderr}`);
const stored = JSON.parse(info.stdout).surfaces;
const ply = `${output}.expected.ply`;
const dec = run(iscCli, ['decode', input, '-o', ply, '--force', ...surfaceArgs]);
fs.rmSync(ply, { force: true });
if (dec.status !== 0) fail(`isc decode ${input} exited ${dec.status}:\n${dec.stderr}`);
const decoded = [...dec.stdout.matchAll(/\(surface (\d+)\): (\d+) vertices[^,\n]*, (\d+) triangles/g)]
  .map((m) => ({ index: Number(m[1]), vertices: Number(m[2]), triangles: Number(m[3]) }));
if (decoded.length === 0) fail(`no surface lines in the isc decode summary:\n${dec.stdout}`);
for (const d of decoded) {
  if (stored[d.index].triangles !== d.triangles) {
    fail(`surface ${d.index}: isc info says ${stored[d.index].triangles} triangles, isc decode ${d.triangles}`);
  }
  if (stored[d.index].vertices !== d.vertices) {
    fail(`surface ${d.index}: isc info says ${stored[d.index].vertices} vertices, isc decode ${d.vertices}`);
  }
}
const nonEmpty = decoded.filter((x) => x.triangles > 0);  // empty surfaces are left out
const expected = {
  objects: nonEmpty.length,
  vertices: nonEmpty.reduce((a, x) => a + x.vertices, 0),
  triangles: nonEmpty.reduce((a, x) => a + x.triangles, 0),
};

const t0 = process.hrtime.bigint();
const conv = run(tool, [input, output, ...toolOptions, '--force', '--quiet']);
const ms = Number(process.hrtime.bigint() - t0) / 1e6;
if (conv.status !== 0) fail(`${path.basename(tool)} exited ${conv.status}:\n${conv.stdout}${conv.stderr}`);
console.log(`${TOOL}: ${path.basename(tool)} ${[path.basename(input), path.basename(output), ...toolOptions].join(' ')} ` +
  `(${ms.toFixed(0)} ms); expecting ${expected.objects} object(s), ${expected.vertices} vertices, ` +
  `${expected.triangles} triangles`);

const ext = path.extname(output).toLowerCase();
const checker = { '.glb': 'check_gltf.mjs', '.gltf': 'check_gltf.mjs', '.obj': 'check_obj.mjs', '.wrl': 'check_vrml.mjs',
  '.stl': 'check_stl.mjs', '.vtk': 'check_vtk.mjs' }[ext];
if (!checker) fail(`no reader check for ${ext}`);
const checkArgs = [path.join(here, checker), output, '--objects', String(expected.objects),
  '--vertices', String(expected.vertices), '--triangles', String(expected.triangles)];
if (toolOptions.includes('--normals')) checkArgs.push('--normals');
// Materials (glTF, VRML): the exported surfaces below the highest isovalue
// are see-through unless --opacity is 1; glTF's are all double-sided.
if (ext !== '.obj' && ext !== '.stl' && ext !== '.vtk') {
  const o = toolOptions.indexOf('--opacity');
  const opacity = o >= 0 ? Number(toolOptions[o + 1]) : 0.4;
  const levels = nonEmpty.map((x) => stored[x.index].isovalue);
  const top = Math.max(...levels);
  checkArgs.push('--transparent', String(opacity < 1 ? levels.filter((c) => c < top).length : 0));
  if (ext !== '.wrl') checkArgs.push('--double-sided', '--isovalues', levels.join(','));
}
if (toolOptions.includes('--z-up')) checkArgs.push('--z-up');
const r = spawnSync(process.execPath, checkArgs, { stdio: 'inherit' });
process.exit(r.status === null ? 1 : r.status);
