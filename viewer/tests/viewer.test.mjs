// Browser tests of the viewer: serve dist/ and a synthetic run folder on 127.0.0.1, load the
// page in Debian's chromium (headless, software WebGL) and check what every layer draws.
//
// Needs `npm run build` first. Env: VIEWER_SCREENSHOT_DIR (default viewer/test-output/),
// CHROMIUM (default /usr/bin/chromium).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { cpSync, existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { startServer } from '../serve.mjs';
import { makeFixture } from '../fixtures/make-fixture.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const dist = resolve(here, '..', 'dist');
const shotDir = resolve(process.env.VIEWER_SCREENSHOT_DIR || join(here, '..', 'test-output'));
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';

let tmp, expected, server, browser, userDataDir;
let main;   // one page shared by the first three tests (they run in order)

before(async () => {
  assert.ok(existsSync(join(dist, 'index.html')), `${dist}/index.html is missing: run 'npm run build' first`);
  assert.ok(existsSync(executablePath), `${executablePath} is missing: apt-get install -y chromium`);
  tmp = mkdtempSync(join(tmpdir(), 'vantage-viewer-'));
  expected = makeFixture(join(tmp, 'run'));
  // A copy that is still "running": run.json has two of the three scans.
  cpSync(join(tmp, 'run'), join(tmp, 'live'), { recursive: true });
  const run = JSON.parse(readFileSync(join(tmp, 'run', 'run.json'), 'utf8'));
  writeFileSync(join(tmp, 'live', 'run.json'),
    JSON.stringify({ ...run, iterations: run.iterations.slice(0, 2), summary: { status: 'running', scans: 2 } }));
  // A copy whose grids have no W_box bit set.
  cpSync(join(tmp, 'run'), join(tmp, 'nowbox'), { recursive: true });
  for (const n of ['001', '002', '003']) {
    const f = join(tmp, 'nowbox', 'scans', n, 'grid.vgrd');
    const g = readFileSync(f);
    for (let i = 52; i < g.length; i++) g[i] &= ~8;
    writeFileSync(f, g);
  }
  server = await startServer({ root: dist, mounts: { '/fixture/': join(tmp, 'run'), '/run/': join(tmp, 'run'),
    '/live/': join(tmp, 'live'), '/nowbox/': join(tmp, 'nowbox') } });
  userDataDir = mkdtempSync(join(tmpdir(), 'vantage-viewer-chromium-'));
  browser = await chromium.launchPersistentContext(userDataDir, {
    executablePath,
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
});

after(async () => {
  await main?.page.close();
  await browser?.close();
  await server?.close();
  for (const d of [tmp, userDataDir]) if (d) rmSync(d, { recursive: true, force: true });
});

/** Opens the viewer at `path` and collects every console error, page error and failed request. */
async function open(path) {
  const page = await browser.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()}`));
  page.on('response', (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
  await page.goto(server.url + path);
  await page.waitForFunction(() => window.__vantageViewer?.ready || window.__vantageViewer?.error, null,
    { timeout: 30000 });
  const error = await page.evaluate(() => window.__vantageViewer.error);
  assert.equal(error, null, `viewer failed: ${error}`);
  return { page, problems };
}

const counts = (page) => page.evaluate(() => window.__vantageViewer.counts());
const waitScan = (page, n) => page.waitForFunction((s) => window.__vantageViewer.scan === s, n, { timeout: 10000 });

function expectedCounts(e, { wboxOnly = true } = {}) {
  const v = wboxOnly ? e.voxels : e.voxelsAll;
  return {
    occupied: v.occupied, unknown: v.unknown, visible: v.visible,
    cloudPoints: e.cloudPoints, treeVertices: e.treeVertices, bestVertices: e.bestVertices,
    chosen: e.treeVertices > 0 ? 1 : 0, pathVertices: e.pathVertices, treeEdges: 0,
    robotMeshes: e.robotMeshes, robotSpheres: 0, objectTriangles: e.objectTriangles, frustum: 1,
  };
}

/** Pixels of the 3-D canvas close to a colour family, counted in the page. */
function pixelCount(page, kind) {
  return page.evaluate((k) => {
    window.__vantageViewer.render();
    const src = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      const r = d[i], gg = d[i + 1], b = d[i + 2];
      if (k === 'blue' && b > 120 && b > r + 70 && b > gg + 40) n++;
      if (k === 'red' && r > 200 && gg < 80 && b < 80) n++;
    }
    return n;
  }, kind);
}

test('loads the run, draws every layer of the last scan, no console errors', async () => {
  main = await open('index.html?run=fixture/');
  const { page, problems } = main;
  assert.equal(await page.evaluate(() => window.__vantageViewer.scans), 3);
  assert.equal(await page.evaluate(() => window.__vantageViewer.scan), 3, 'opens at the last scan');
  assert.deepEqual(await counts(page), expectedCounts(expected[2]));
  // The side panel shows the scan's figures from run.json.
  const coverage = await page.locator('[data-figure="coverage"]').textContent();
  const run = await (await fetch(`${server.url}fixture/run.json`)).json();
  assert.equal(coverage, `${(run.iterations[2].coverage * 100).toFixed(1)} %`);
  assert.equal(await page.locator('[data-figure="path length"]').textContent(), run.iterations[2].path_length.toFixed(3));
  assert.equal(await page.locator('#chart svg circle').count(), 3, 'one chart dot per scan');
  // Something was really drawn: blue occupied voxels and red best vertices are on screen.
  assert.ok(await pixelCount(page, 'blue') > 300, 'occupied voxels visible on the canvas');
  mkdirSync(shotDir, { recursive: true });
  await page.screenshot({ path: join(shotDir, 'viewer-scan3.png') });
  assert.deepEqual(problems, []);
});

test('the slider, the keyboard, the chart and the play button change the scan', async () => {
  const { page, problems } = main;
  const slider = page.locator('#scan-slider');
  await slider.fill('1');
  await waitScan(page, 1);
  assert.deepEqual(await counts(page), expectedCounts(expected[0]), 'scan 1: no tree, its own grid and cloud');
  assert.equal(await page.locator('#scan-label').textContent(), 'scan 1 / 3');
  await page.screenshot({ path: join(shotDir, 'viewer-scan1.png') });
  await slider.fill('2');
  await waitScan(page, 2);
  assert.deepEqual(await counts(page), expectedCounts(expected[1]));
  await page.keyboard.press('ArrowRight');
  await waitScan(page, 3);
  assert.deepEqual(await counts(page), expectedCounts(expected[2]));
  await page.locator('#chart svg circle').nth(0).click();
  await waitScan(page, 1);
  // Play from scan 1 runs to the last scan and stops.
  await page.locator('#play').click();
  await waitScan(page, 3);
  assert.deepEqual(await counts(page), expectedCounts(expected[2]));
  assert.equal(await page.locator('#play').textContent(), '▶', 'play stops at the last scan');
  assert.deepEqual(problems, []);
});

test('toggles hide a layer and only that layer', async () => {
  const { page, problems } = main;
  assert.equal(await page.evaluate(() => window.__vantageViewer.scan), 3);
  const full = expectedCounts(expected[2]);
  const blueOn = await pixelCount(page, 'blue');
  const toggles = { occupied: ['occupied'], unknown: ['unknown'], visible: ['visible'], cloud: ['cloudPoints'],
    tree: ['treeVertices'], best: ['bestVertices', 'chosen'], path: ['pathVertices'], robot: ['robotMeshes'],
    object: ['objectTriangles'], frustum: ['frustum'] };
  for (const [layer, keys] of Object.entries(toggles)) {
    await page.locator(`#layer-${layer}`).uncheck();
    const want = { ...full };
    for (const k of keys) want[k] = 0;
    assert.deepEqual(await counts(page), want, `with '${layer}' off`);
    if (layer === 'occupied') {
      const blueOff = await pixelCount(page, 'blue');
      assert.ok(blueOff < blueOn / 4, `blue pixels ${blueOn} -> ${blueOff} with occupied voxels hidden`);
    }
    await page.locator(`#layer-${layer}`).check();
    assert.deepEqual(await counts(page), full, `with '${layer}' back on`);
  }
  // The robot draws its visual geometry (the base's mesh in its colour); the collision spheres of
  // its meshes are a layer of their own, off by default.
  const shapes = await page.evaluate(() => window.__vantageViewer.robotShapes());
  assert.deepEqual(shapes[0].map((m) => m.vertices), [8, shapes[0][1].vertices], 'base: mesh, then cylinder');
  assert.deepEqual(shapes[0][0].color.map((c) => Math.round(c * 100) / 100), [0.2, 0.4, 0.8]);
  await page.locator('#layer-robotSpheres').check();
  assert.equal((await counts(page)).robotSpheres, 3);
  await page.locator('#layer-robotSpheres').uncheck();
  // Tree edges are off by default; on, they join every non-root vertex to its parent.
  await page.locator('#layer-edges').check();
  assert.equal((await counts(page)).treeEdges, expected[2].treeVertices - 1);
  await page.locator('#layer-edges').uncheck();
  // Off, "W_box only" also draws the cells outside W_box (the fixture's table-top layer).
  await page.locator('#layer-wboxOnly').uncheck();
  await page.waitForFunction((n) => window.__vantageViewer.counts().occupied === n, expected[2].voxelsAll.occupied);
  assert.deepEqual(await counts(page), expectedCounts(expected[2], { wboxOnly: false }));
  assert.deepEqual(problems, []);
  await page.close();
  main = null;
});

test('the run location: default run/ and an absolute URL without a trailing slash', async () => {
  for (const path of ['', `index.html?run=${encodeURIComponent(`${server.url}fixture`)}&scan=2`]) {
    const { page, problems } = await open(path);
    const want = path ? 2 : 3;
    assert.equal(await page.evaluate(() => window.__vantageViewer.scan), want);
    assert.deepEqual(await counts(page), expectedCounts(expected[want - 1]));
    assert.deepEqual(problems, []);
    await page.close();
  }
});

test('grids without the W_box bit are drawn whole, and the panel says so', async () => {
  const { page, problems } = await open('index.html?run=nowbox/');
  assert.deepEqual(await counts(page), expectedCounts(expected[2], { wboxOnly: false }));
  assert.match(await page.locator('#status').textContent(), /no cell has the W_box bit/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a running run is followed: a new scan in run.json is shown', async () => {
  const { page, problems } = await open('index.html?run=live/');
  assert.equal(await page.evaluate(() => window.__vantageViewer.scans), 2);
  assert.deepEqual(await counts(page), expectedCounts(expected[1]));
  cpSync(join(tmp, 'run', 'run.json'), join(tmp, 'live', 'run.json'));   // the run writes scan 3
  await page.waitForFunction(() => window.__vantageViewer.scan === 3, null, { timeout: 15000 });
  assert.deepEqual(await counts(page), expectedCounts(expected[2]));
  assert.equal(await page.locator('#chart svg circle').count(), 3);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a missing run says so in the panel', async () => {
  const page = await browser.newPage();
  await page.goto(`${server.url}index.html?run=nothing-here/`);
  await page.waitForFunction(() => window.__vantageViewer?.error, null, { timeout: 15000 });
  const err = await page.evaluate(() => window.__vantageViewer.error);
  assert.match(err, /nothing-here\/run\.json: HTTP 404/);
  assert.match(await page.locator('#status').textContent(), /HTTP 404/);
  await page.close();
});
