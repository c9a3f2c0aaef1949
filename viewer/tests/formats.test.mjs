// Parsers of the run-folder files, on hand-built buffers and on the synthetic fixture.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { parsePly, parseVgrd, classifyGrid, parseVtre, topVertices } from '../src/formats.js';
import { makeFixture } from '../fixtures/make-fixture.mjs';

const ab = (buf) => buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);

function vgrd(nx, ny, nz, origin, res, cells) {
  const b = Buffer.alloc(52 + cells.length);
  b.write('VGRD', 0, 'latin1'); b.writeUInt32LE(1, 4);
  b.writeInt32LE(nx, 8); b.writeInt32LE(ny, 12); b.writeInt32LE(nz, 16);
  origin.forEach((v, i) => b.writeDoubleLE(v, 20 + 8 * i));
  b.writeDoubleLE(res, 44);
  Buffer.from(cells).copy(b, 52);
  return ab(b);
}

test('grid.vgrd: header, cell order (x fastest) and disjoint classes', () => {
  // 3 x 2 x 1 cells of 0.5 m from (1, 2, 3): occupied, unknown, visible unknown, free,
  // occupied outside W_box, unknown+W_box.
  const cells = [2 | 8, 1 | 8, 1 | 4 | 8, 0 | 8, 2, 1 | 8];
  const g = parseVgrd(vgrd(3, 2, 1, [1, 2, 3], 0.5, cells));
  assert.deepEqual([g.nx, g.ny, g.nz, g.resolution], [3, 2, 1, 0.5]);
  assert.deepEqual(g.origin, [1, 2, 3]);
  const all = classifyGrid(g, false);
  assert.deepEqual([...all.occupied], [1.25, 2.25, 3.25, 1.75, 2.75, 3.25]);
  assert.deepEqual([...all.unknown], [1.75, 2.25, 3.25, 2.25, 2.75, 3.25]);
  assert.deepEqual([...all.visible], [2.25, 2.25, 3.25]);
  const inside = classifyGrid(g, true);
  assert.deepEqual([...inside.occupied], [1.25, 2.25, 3.25]);
  assert.equal(inside.unknown.length, 6);
});

test('grid.vgrd: bad magic, version and truncation are reported with the file name', () => {
  const good = new Uint8Array(vgrd(2, 2, 2, [0, 0, 0], 1, new Array(8).fill(1)));
  const bad = good.slice(); bad[0] = 88;
  assert.throws(() => parseVgrd(bad.buffer, 'a/grid.vgrd'), /a\/grid\.vgrd: magic 'XGRD', expected 'VGRD'/);
  const v2 = good.slice(); v2[4] = 2;
  assert.throws(() => parseVgrd(v2.buffer, 'g'), /g: version 2/);
  assert.throws(() => parseVgrd(good.slice(0, 55).buffer, 'g'), /need 60 bytes, file has 55/);
});

test('tree.vtre: every section read at its offset', () => {
  const n = 3, dim = 2, m = 2;
  const b = Buffer.alloc(24 + 12 * n + 4 * n + 4 * n + 12 * m + 4 * n * dim);
  b.write('VTRE', 0, 'latin1'); b.writeUInt32LE(1, 4); b.writeUInt32LE(n, 8); b.writeUInt32LE(dim, 12);
  b.writeInt32LE(2, 16); b.writeUInt32LE(m, 20);
  let o = 24;
  for (const v of [0, 0, 1, 1, 0, 1, 2, 0, 1]) { b.writeFloatLE(v, o); o += 4; }
  for (const v of [0, 0.5, 0.75]) { b.writeFloatLE(v, o); o += 4; }
  for (const v of [-1, 0, 0]) { b.writeInt32LE(v, o); o += 4; }
  for (const v of [0, 0, 1, 2, 0, 1]) { b.writeFloatLE(v, o); o += 4; }
  for (const v of [0, 0, 1, 0, 2, 0]) { b.writeFloatLE(v, o); o += 4; }
  const t = parseVtre(ab(b));
  assert.deepEqual([t.n, t.dim, t.best, t.m], [3, 2, 2, 2]);
  assert.deepEqual([...t.positions], [0, 0, 1, 1, 0, 1, 2, 0, 1]);
  assert.deepEqual([...t.scores], [0, 0.5, 0.75]);
  assert.deepEqual([...t.parents], [-1, 0, 0]);
  assert.deepEqual([...t.path], [0, 0, 1, 2, 0, 1]);
  assert.deepEqual([...t.states], [0, 0, 1, 0, 2, 0]);
  b.writeInt32LE(3, 16);
  assert.throws(() => parseVtre(ab(b), 't.vtre'), /t\.vtre: best vertex 3 outside \[-1, 3\)/);
  assert.throws(() => parseVtre(ab(b.subarray(0, 40)), 't.vtre'), /need \d+ bytes, file has 40/);
});

test('topVertices: the top fraction by score, at least one, highest first', () => {
  assert.deepEqual(topVertices(Float32Array.from([0.1, 0.9, 0.5, 0.7]), 0.5), [1, 3]);
  assert.deepEqual(topVertices(Float32Array.from([0.1, 0.9, 0.5]), 0.01), [1]);
  assert.deepEqual(topVertices(new Float32Array(0), 0.01), []);
  assert.equal(topVertices(new Float32Array(200), 0.01).length, 2);
});

test('PLY: vertices with colour, faces fanned into triangles, other layouts', () => {
  const header = 'ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n' +
    'property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n' +
    'element face 1\nproperty list uchar int vertex_indices\nend_header\n';
  const body = Buffer.alloc(4 * 15 + 1 + 16);
  [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]].forEach((p, i) => {
    p.forEach((v, a) => body.writeFloatLE(v, 15 * i + 4 * a));
    body.writeUInt8(10 * i, 15 * i + 12); body.writeUInt8(1, 15 * i + 13); body.writeUInt8(255, 15 * i + 14);
  });
  body.writeUInt8(4, 60);
  [0, 1, 2, 3].forEach((v, i) => body.writeInt32LE(v, 61 + 4 * i));
  const ply = parsePly(ab(Buffer.concat([Buffer.from(header), body])));
  assert.equal(ply.vertexCount, 4);
  assert.deepEqual([...ply.positions], [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]);
  assert.deepEqual([...ply.colors], [0, 1, 255, 10, 1, 255, 20, 1, 255, 30, 1, 255]);
  assert.deepEqual([...ply.indices], [0, 1, 2, 0, 2, 3]);
  // Double coordinates in another order, no colour.
  const h2 = 'ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double z\nproperty double x\n' +
    'property double y\nend_header\n';
  const b2 = Buffer.alloc(24); b2.writeDoubleLE(3, 0); b2.writeDoubleLE(1, 8); b2.writeDoubleLE(2, 16);
  const p2 = parsePly(ab(Buffer.concat([Buffer.from(h2), b2])));
  assert.deepEqual([...p2.positions], [1, 2, 3]);
  assert.equal(p2.colors, null);
  assert.throws(() => parsePly(ab(Buffer.from('ply\nformat ascii 1.0\nend_header\n')), 'x.ply'), /x\.ply: PLY format 'ascii'/);
  assert.throws(() => parsePly(ab(Buffer.concat([Buffer.from(h2), b2.subarray(0, 10)])), 'y.ply'), /y\.ply: file ends inside the vertex data/);
});

test('the fixture run parses and its files agree with run.json', () => {
  const dir = mkdtempSync(join(tmpdir(), 'vantage-fixture-'));
  try {
    const expected = makeFixture(dir);
    const run = JSON.parse(readFileSync(join(dir, 'run.json'), 'utf8'));
    assert.equal(run.format, 'vantage-run');
    assert.equal(run.iterations.length, expected.length);
    const robot = JSON.parse(readFileSync(join(dir, 'robot.json'), 'utf8'));
    for (const it of run.iterations) assert.equal(it.link_poses.length, robot.links.length);
    const obj = parsePly(ab(readFileSync(join(dir, 'object.ply'))));
    assert.equal(obj.indices.length / 3, expected[0].objectTriangles);
    let cloud = 0;
    expected.forEach((e, i) => {
      const s = join(dir, 'scans', String(i + 1).padStart(3, '0'));
      const c = classifyGrid(parseVgrd(ab(readFileSync(join(s, 'grid.vgrd')))), true);
      assert.deepEqual([c.occupied.length / 3, c.unknown.length / 3, c.visible.length / 3],
        [e.voxels.occupied, e.voxels.unknown, e.voxels.visible]);
      const pts = parsePly(ab(readFileSync(join(s, 'points.ply'))));
      assert.equal(pts.vertexCount, run.iterations[i].points_added);
      cloud += pts.vertexCount;
      assert.equal(cloud, e.cloudPoints);
      if (i > 0) {
        const t = parseVtre(ab(readFileSync(join(s, 'tree.vtre'))));
        assert.equal(t.n, e.treeVertices);
        assert.equal(t.m, e.pathVertices);
        // The path ends at the chosen vertex, whose sensor position is the scan's sensor pose.
        const last = [...t.path.subarray(3 * (t.m - 1))];
        const pose = run.iterations[i].sensor_pose.slice(0, 3);
        last.forEach((v, a) => assert.ok(Math.abs(v - pose[a]) < 1e-5));
        assert.deepEqual(last, [...t.positions.subarray(3 * t.best, 3 * t.best + 3)]);
      }
    });
    assert.equal(parsePly(ab(readFileSync(join(dir, 'cloud.ply')))).vertexCount, cloud);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
