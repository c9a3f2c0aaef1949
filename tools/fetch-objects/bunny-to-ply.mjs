// Converts the npm package `bunny` (the Stanford bunny, public domain; y up) into a PLY mesh
// with z up, in the package's own units (the scene scales objects to their configured height).
// Usage: node bunny-to-ply.mjs OUT.ply
import { createRequire } from 'node:module';
import { mkdirSync, renameSync, writeFileSync } from 'node:fs';
import { dirname } from 'node:path';

const require = createRequire(import.meta.url);
const bunny = require('bunny');
const out = process.argv[2];
if (!out) {
  console.error('usage: node bunny-to-ply.mjs OUT.ply');
  process.exit(2);
}
const lines = [
  'ply',
  'format ascii 1.0',
  'comment Stanford bunny (public domain), from the npm package "bunny"; z up',
  `element vertex ${bunny.positions.length}`,
  'property float x',
  'property float y',
  'property float z',
  `element face ${bunny.cells.length}`,
  'property list uchar int vertex_indices',
  'end_header',
];
// y up -> z up: rotate +90 degrees about x, (x, y, z) -> (x, -z, y).
for (const [x, y, z] of bunny.positions) lines.push(`${x} ${-z} ${y}`);
for (const cell of bunny.cells) lines.push(`${cell.length} ${cell.join(' ')}`);
mkdirSync(dirname(out), { recursive: true });
const tmp = `${out}.tmp.${process.pid}`;
writeFileSync(tmp, lines.join('\n') + '\n');
renameSync(tmp, out);
console.log(`wrote ${out}: ${bunny.positions.length} vertices, ${bunny.cells.length} faces`);
