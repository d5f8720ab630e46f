#!/usr/bin/env node
// STL written by a third-party tool comes back through stl2isc exactly:
// isc2stl writes IN.isc's surface, three.js's STLLoader reads it and
// three.js's STLExporter writes it again, binary and ASCII. stl2isc
// (--method transcode) must then transcode each exactly: max vertex error 0,
// no cell with another topology, and the decoded mesh of the new .isc must
// have the counts of IN.isc's surface. The ASCII file's coordinates are the
// exporter's own decimal text, so this also checks the reader's number
// parsing against JavaScript's float printing.
// Usage: node stl_third_party.mjs --isc-cli PATH --isc2stl PATH --stl2isc PATH IN.isc WORK_DIR
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { importPackage, fail } from './common.mjs';

const TOOL = 'stl_third_party';
const argv = process.argv.slice(2);
const opt = {};
const rest = [];
for (let i = 0; i < argv.length; ++i) {
  if (argv[i].startsWith('--')) opt[argv[i].slice(2)] = argv[++i];
  else rest.push(argv[i]);
}
if (!opt['isc-cli'] || !opt.isc2stl || !opt.stl2isc || rest.length !== 2) {
  fail(TOOL, 'usage: --isc-cli PATH --isc2stl PATH --stl2isc PATH IN.isc WORK_DIR');
}
const [input, work] = rest;
fs.mkdirSync(work, { recursive: true });
const run = (cmd, args) => {
  const r = spawnSync(cmd, args, { encoding: 'utf8', maxBuffer: 256 << 20 });
  if (r.error) fail(TOOL, `cannot run ${cmd}: ${r.error.message}`);
  if (r.status !== 0) fail(TOOL, `${path.basename(cmd)} ${args.join(' ')} exited ${r.status}:\n${r.stdout}${r.stderr}`);
  return r.stdout;
};
const THREE = await importPackage(TOOL, 'three');
const { STLLoader } = await importPackage(TOOL, 'three/addons/loaders/STLLoader.js');
const { STLExporter } = await importPackage(TOOL, 'three/addons/exporters/STLExporter.js');

const info = JSON.parse(run(opt['isc-cli'], ['info', input, '--json']));
const want = info.surfaces[0];
const ours = path.join(work, 'isc2stl.stl');
run(opt.isc2stl, [input, ours, '--surface', '0', '--force', '--quiet']);
const bytes = fs.readFileSync(ours);
const geometry = new STLLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
const mesh = new THREE.Mesh(geometry);
const exporter = new STLExporter();
const files = {
  binary: path.join(work, 'stlexporter_binary.stl'),
  ascii: path.join(work, 'stlexporter_ascii.stl'),
};
fs.writeFileSync(files.binary, Buffer.from(exporter.parse(mesh, { binary: true }).buffer));
fs.writeFileSync(files.ascii, exporter.parse(mesh, { binary: false }));
for (const [kind, file] of Object.entries(files)) {
  const out = path.join(work, `${kind}.isc`);
  const report = JSON.parse(run(opt.stl2isc, [file, out, '--method', 'transcode', '--tbits', String(want.tbits),
    '--json', '--force']));
  const t = report.transcode;
  if (report.method !== 'transcode' || !t) fail(TOOL, `${kind}: not transcoded: ${report.why}`);
  if (t.max_vertex_error !== 0) fail(TOOL, `${kind}: max vertex error ${t.max_vertex_error}, expected 0`);
  if (t.topology_differences !== 0) fail(TOOL, `${kind}: ${t.topology_differences} cells with another topology`);
  if (report.input.vertices !== want.vertices) {
    fail(TOOL, `${kind}: the STL reader welded ${report.input.vertices} vertices, the surface has ${want.vertices}`);
  }
  const got = JSON.parse(run(opt['isc-cli'], ['info', out, '--json'])).surfaces[0];
  if (got.vertices !== want.vertices || got.triangles !== want.triangles) {
    fail(TOOL, `${kind}: ${got.vertices} vertices, ${got.triangles} triangles; the surface has ` +
      `${want.vertices}, ${want.triangles}`);
  }
  console.log(`${TOOL}: OK three.js r${THREE.REVISION} STLExporter ${kind} (${fs.statSync(file).size} bytes): ` +
    `transcoded exactly, ${got.vertices} vertices, ${got.triangles} triangles`);
}
