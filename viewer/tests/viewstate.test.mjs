// The colour maps and the URL view state, without a browser.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { turbo, viridis, scanColor, scoreColor } from '../src/colormaps.js';
import { readViewState, writeViewState } from '../src/viewstate.js';

const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

test('viridis and turbo match their published end and middle colours', () => {
  // viridis: #440154, #21918c, #fde725; turbo: #30123b .. #7a0403 (the fit is within a few %).
  const hex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16) / 255);
  assert.ok(dist(viridis(0), hex('#440154')) < 0.03);
  assert.ok(dist(viridis(0.5), hex('#21918c')) < 0.03);
  assert.ok(dist(viridis(1), hex('#fde725')) < 0.03);
  assert.ok(dist(turbo(0.5), hex('#a4fc3c')) < 0.12, `turbo(0.5) ${turbo(0.5)}`);
  for (const t of [-1, 0, 0.3, 1, 2]) for (const v of [...turbo(t), ...viridis(t)]) assert.ok(v >= 0 && v <= 1);
});

test('every scan of 25 has its own colour, none near the background', () => {
  const bg = [0x1b / 255, 0x1f / 255, 0x27 / 255];
  const cs = Array.from({ length: 25 }, (_, i) => scanColor(i + 1, 25));
  for (let i = 0; i < 25; i++) {
    assert.ok(dist(cs[i], bg) > 0.35, `scan ${i + 1} ${cs[i]} too close to the background`);
    if (i > 0) assert.ok(dist(cs[i], cs[i - 1]) > 0.03, `scans ${i} and ${i + 1} look alike`);
  }
  assert.deepEqual(scoreColor(5, 0, 10), viridis(0.5));
  assert.deepEqual(scoreColor(3, 3, 3), viridis(1), 'a tree whose scores are all equal: the top colour');
});

test('the view state survives a round trip through the URL and keeps other parameters', () => {
  const state = { scan: 7, cam: [1.23456, -2, 0.5, 0, 0, 0.6], fov: 35, layers: ['object', 'cloud'],
    voxelOpacity: 0.25, pointSizeMm: 4, treeOpacity: 0.3 };
  const p = writeViewState(new URLSearchParams('run=runs/demo/&quality=low'), state);
  assert.equal(p.get('run'), 'runs/demo/');
  assert.equal(p.get('quality'), 'low');
  const back = readViewState(new URLSearchParams(p.toString()));
  assert.deepEqual(back, { ...state, cam: [1.2346, -2, 0.5, 0, 0, 0.6] });
  assert.deepEqual(readViewState(new URLSearchParams('scan=x&cam=1,2,3&voxel=3&fov=0')), {}, 'malformed values are ignored');
});
