// Browser tests of the view controls (issue 18): the default framing, the layer panel and its
// colour maps, see-through voxels, the point size, the world axes and scale, the view presets,
// the chart's legend, the PNG and the view state in the URL. Same set-up as viewer.test.mjs:
// dist/ and the synthetic run of fixtures/make-fixture.mjs on 127.0.0.1, Debian's chromium.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { startServer } from '../serve.mjs';
import { makeFixture } from '../fixtures/make-fixture.mjs';
import { parseVtre } from '../src/formats.js';
import { scanColor, viridis } from '../src/colormaps.js';

const here = dirname(fileURLToPath(import.meta.url));
const dist = resolve(here, '..', 'dist');
const shotDir = resolve(process.env.VIEWER_SCREENSHOT_DIR || join(here, '..', 'test-output'));
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';

let tmp, server, browser, userDataDir, run;

before(async () => {
  assert.ok(existsSync(join(dist, 'index.html')), `${dist}/index.html is missing: run 'npm run build' first`);
  assert.ok(existsSync(executablePath), `${executablePath} is missing: apt-get install -y chromium`);
  tmp = mkdtempSync(join(tmpdir(), 'vantage-view-'));
  makeFixture(join(tmp, 'run'));
  run = JSON.parse(readFileSync(join(tmp, 'run', 'run.json'), 'utf8'));
  server = await startServer({ root: dist, mounts: { '/run/': join(tmp, 'run') } });
  userDataDir = mkdtempSync(join(tmpdir(), 'vantage-view-chromium-'));
  browser = await chromium.launchPersistentContext(userDataDir, {
    executablePath,
    headless: true,
    acceptDownloads: true,
    viewport: { width: 1280, height: 800 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  mkdirSync(shotDir, { recursive: true });
});

after(async () => {
  await browser?.close();
  await server?.close();
  for (const d of [tmp, userDataDir]) if (d) rmSync(d, { recursive: true, force: true });
});

async function open(query = '') {
  const page = await browser.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  await page.goto(`${server.url}index.html?quality=low${query}`);
  await page.waitForFunction(() => window.__vantageViewer?.ready || window.__vantageViewer?.error, null, { timeout: 30000 });
  assert.equal(await page.evaluate(() => window.__vantageViewer.error), null);
  return { page, problems };
}

const hook = (page, fn, arg) => page.evaluate(fn, arg);
/** Shows only the layers named (unchecks every other layer's box; "inside W_box only" is kept). */
async function only(page, names) {
  await page.evaluate((keep) => {
    for (const box of document.querySelectorAll('#layers input[data-layer]')) {
      if (box.dataset.layer === 'wboxOnly') continue;
      const on = keep.includes(box.dataset.layer);
      if (box.checked !== on) box.click();
    }
  }, names);
}

// In-page pixel helpers: the 3-D canvas read back after a render.
async function installPixels(page) {
  await page.evaluate(() => {
    window.__px = {
      grab() {
        window.__vantageViewer.render();
        const src = document.querySelector('#view canvas');
        const c = document.createElement('canvas');
        c.width = src.width; c.height = src.height;
        const g = c.getContext('2d');
        g.drawImage(src, 0, 0);
        return g.getImageData(0, 0, c.width, c.height).data;
      },
      /** Fraction of the canvas not of the background colour #1b1f27. */
      covered() {
        const d = this.grab();
        let n = 0;
        for (let i = 0; i < d.length; i += 4) {
          if (Math.abs(d[i] - 0x1b) + Math.abs(d[i + 1] - 0x1f) + Math.abs(d[i + 2] - 0x27) > 24) n++;
        }
        return n / (d.length / 4);
      },
      count(kind) {
        const d = this.grab();
        let n = 0;
        for (let i = 0; i < d.length; i += 4) {
          const r = d[i], g = d[i + 1], b = d[i + 2];
          if (kind === 'red' && r > 180 && g < 130 && b < 120) n++;
          if (kind === 'green' && g > 150 && r < 130 && b < 150) n++;
          if (kind === 'blue' && b > 180 && r < 130 && g < 180) n++;
        }
        return n;
      },
    };
  });
}

const srgbToLinear = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
const near = (a, b, tol, msg) => {
  assert.equal(a.length, b.length, msg);
  a.forEach((v, i) => assert.ok(Math.abs(v - b[i]) <= tol, `${msg}: ${a} vs ${b}`));
};
const sub = (a, b) => a.map((v, i) => v - b[i]);
const unit = (a) => { const n = Math.hypot(...a); return a.map((v) => v / n); };
const dot = (a, b) => a.reduce((s, v, i) => s + v * b[i], 0);

test('the default camera frames the object: it covers at least 15 % of the frame', async () => {
  const { page, problems } = await open();
  await installPixels(page);
  const box = await hook(page, () => window.__vantageViewer.objectBox());
  // The object box is the mesh's (the fixture's sphere, r = 0.09 at z = 0.53), not W_box.
  near(box.min, [-0.09, -0.09, 0.44], 0.01, 'object box min');
  near(box.max, [0.09, 0.09, 0.62], 0.01, 'object box max');
  for (const c of await hook(page, () => window.__vantageViewer.objectBoxNdc())) {
    assert.ok(Math.abs(c[0]) <= 1 && Math.abs(c[1]) <= 1, `object box corner at NDC ${c} is outside the frame`);
  }
  await only(page, ['object']);
  const c = await hook(page, () => window.__vantageViewer.counts());
  assert.ok(c.objectTriangles > 0 && c.occupied === 0 && c.cloudPoints === 0 && c.robotMeshes === 0);
  const covered = await hook(page, () => window.__px.covered());
  assert.ok(covered >= 0.15, `the object covers ${(covered * 100).toFixed(1)} % of the default frame`);
  assert.ok(covered < 0.8, `the object covers ${(covered * 100).toFixed(1)} %: cut off?`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('layer panel: every layer has a box; the tree is faint at scan 2+ and coloured by score with a colour bar', async () => {
  const { page, problems } = await open();
  const names = await page.$$eval('#layers input[data-layer]', (els) => els.map((e) => e.dataset.layer));
  for (const n of ['tree', 'occupied', 'unknown', 'visible', 'cloud', 'object', 'robot', 'path', 'frustum', 'axes']) {
    assert.ok(names.includes(n), `no box for layer '${n}'`);
  }
  for (const scan of [2, 3]) {
    await hook(page, (s) => window.__vantageViewer.setScan(s), scan);
    const op = await hook(page, () => window.__vantageViewer.treeOpacity());
    assert.ok(op <= 0.35, `tree drawn at opacity ${op} at scan ${scan}: not faint`);
    const tree = parseVtre((b => b.buffer.slice(b.byteOffset, b.byteOffset + b.length))(
      readFileSync(join(tmp, 'run', 'scans', `00${scan}`, 'tree.vtre'))));
    const scores = [...tree.scores];
    const lo = Math.min(...scores), hi = Math.max(...scores);
    const keys = await hook(page, () => window.__vantageViewer.keys());
    near([keys.tree.lo, keys.tree.hi], [lo, hi], 1e-6, 'colour bar range');
    for (const [i, t] of [[scores.indexOf(hi), 1], [scores.indexOf(lo), 0], [scores.findIndex((v) => v > lo && v < hi), null]]) {
      const want = viridis(t ?? (scores[i] - lo) / (hi - lo)).map(srgbToLinear);
      near(await hook(page, (k) => window.__vantageViewer.treeColor(k), i), want, 2e-3, `colour of vertex ${i} (score ${scores[i]})`);
    }
  }
  // The colour bar is drawn over the view: viridis' yellow end (#fde725) is in the HUD (the
  // cloud's key, which has a yellow too, hidden with the cloud).
  await page.locator('#layer-cloud').uncheck();
  const yellow = () => page.evaluate(() => {
    window.__vantageViewer.render();
    const h = document.getElementById('hud');
    const d = h.getContext('2d').getImageData(0, 0, h.width, h.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 230 && d[i + 1] > 200 && d[i + 2] < 90 && d[i + 3] === 255) n++;
    return n;
  });
  const withBar = await yellow();
  assert.ok(withBar > 30, `colour bar: ${withBar} yellow pixels`);
  await page.locator('#setting-treeOpacity').fill('1');
  assert.equal(await hook(page, () => window.__vantageViewer.treeOpacity()), 1);
  await page.locator('#layer-tree').uncheck();
  assert.equal((await hook(page, () => window.__vantageViewer.keys())).tree, null, 'no colour bar with the tree hidden');
  assert.equal(await yellow(), 0, 'the colour bar is gone with the tree hidden');
  assert.deepEqual(problems, []);
  await page.close();
});

test('voxels leave the cloud visible; at opacity 1 they hide it', async () => {
  const { page, problems } = await open();
  await installPixels(page);
  const m = await hook(page, () => window.__vantageViewer.voxelMaterial('occupied'));
  assert.ok(m.transparent && !m.depthWrite && m.opacity < 0.6, `occupied voxel material ${JSON.stringify(m)}`);
  await only(page, ['cloud']);
  await page.evaluate(() => { window.__cloudOnly = window.__px.grab(); });
  /** Of the pixels the cloud alone covers, the fraction that keeps its colour (within 12). */
  const kept = () => page.evaluate(() => {
    const a = window.__cloudOnly, b = window.__px.grab();
    let n = 0, same = 0;
    for (let i = 0; i < a.length; i += 4) {
      if (Math.abs(a[i] - 0x1b) + Math.abs(a[i + 1] - 0x1f) + Math.abs(a[i + 2] - 0x27) <= 24) continue;
      n++;
      if (Math.abs(a[i] - b[i]) <= 12 && Math.abs(a[i + 1] - b[i + 1]) <= 12 && Math.abs(a[i + 2] - b[i + 2]) <= 12) same++;
    }
    return { n, fraction: same / n };
  });
  await only(page, ['cloud', 'occupied', 'unknown', 'visible', 'object']);
  const see = await kept();
  assert.ok(see.n > 500, `the cloud covers ${see.n} pixels`);
  assert.ok(see.fraction > 0.9, `with voxels and mesh drawn, ${(see.fraction * 100).toFixed(1)} % of the cloud keeps its colour`);
  await page.locator('#setting-voxelOpacity').fill('1');
  const solid = await kept();
  assert.ok(solid.fraction < 0.6, `solid voxels: ${(solid.fraction * 100).toFixed(1)} % of the cloud still shows`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('the cloud is coloured by scan on a continuous map, with a key and a point-size control', async () => {
  const { page, problems } = await open();
  await installPixels(page);
  const span = Math.max(run.iterations.length, run.config.recon.max_scans);
  const colours = await hook(page, () => window.__vantageViewer.cloudScanColors());
  assert.equal(colours.length, 3);
  colours.forEach((c, i) => near(c, scanColor(i + 1, span).map(srgbToLinear), 2e-3, `scan ${i + 1}'s colour`));
  for (let i = 1; i < 3; i++) assert.ok(Math.hypot(...sub(colours[i], colours[i - 1])) > 0.1, 'scans look alike');
  assert.deepEqual((await hook(page, () => window.__vantageViewer.keys())).cloud, { scans: span, current: 3 });
  await only(page, ['cloud']);
  const small = await hook(page, () => window.__px.covered());
  await page.locator('#setting-pointSizeMm').fill('12');
  assert.equal((await hook(page, () => window.__vantageViewer.settings())).pointSizeMm, 12);
  const big = await hook(page, () => window.__px.covered());
  assert.ok(big > 1.5 * small, `point size 12 mm covers ${big}, the default ${small}`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('world axes with a scale', async () => {
  const { page, problems } = await open();
  await installPixels(page);
  await page.locator('#view-all').click();
  await only(page, ['axes']);
  for (const k of ['red', 'green', 'blue']) {
    const n = await hook(page, (kind) => window.__px.count(kind), k);
    assert.ok(n > 30, `${k} axis: ${n} pixels`);
  }
  const farScale = (await hook(page, () => window.__vantageViewer.keys())).scale;
  await page.locator('#view-reset').click();
  const nearScale = (await hook(page, () => window.__vantageViewer.keys())).scale;
  for (const s of [farScale, nearScale]) assert.ok(s.px >= 14 && s.px <= 141, `scale bar ${s.px} px`);
  assert.ok(nearScale.pxPerM > 1.5 * farScale.pxPerM, 'the scale bar follows the zoom');
  assert.ok(Math.abs(nearScale.px - nearScale.metres * nearScale.pxPerM) < 1e-6);
  await page.locator('#layer-axes').uncheck();
  assert.ok(await hook(page, () => window.__px.count('red')) < 5, 'axes hidden');
  assert.deepEqual(problems, []);
  await page.close();
});

test('the view presets move the camera', async () => {
  const { page, problems } = await open();
  const view = () => hook(page, () => window.__vantageViewer.view());
  const initial = await view();
  const it = run.iterations[2];
  const checks = {
    top: (v) => assert.ok(unit(sub(v.position, v.target))[2] > 0.99, 'top: looks down'),
    front: (v) => assert.ok(dot(unit(sub(v.position, v.target)), [0, -1, 0]) > 0.99, 'front: from -y'),
    sensor: (v) => {
      near(v.position, it.sensor_pose.slice(0, 3), 1e-4, 'sensor: at the sensor');
      assert.ok(Math.abs(v.fov - (run.sensor.fov_v * 180) / Math.PI) < 1e-6, 'sensor: its field of view');
      const [x, y, z, w] = it.sensor_pose.slice(3);   // the sensor's +x axis in the world
      const fwd = [1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)];
      assert.ok(dot(unit(sub(v.target, v.position)), fwd) > 0.999, 'sensor: along its +x axis');
    },
    fit: async () => {
      const ndc = await hook(page, () => window.__vantageViewer.objectBoxNdc());
      assert.ok(ndc.every((c) => Math.abs(c[0]) <= 1 && Math.abs(c[1]) <= 1), 'fit: the object box is in the frame');
      assert.ok(Math.max(...ndc.map((c) => Math.max(Math.abs(c[0]), Math.abs(c[1])))) > 0.7, 'fit: and fills it');
    },
    all: () => {},
    reset: (v) => { near(v.position, initial.position, 1e-6, 'reset'); near(v.target, initial.target, 1e-6, 'reset'); },
  };
  let before = initial;
  for (const name of ['top', 'front', 'sensor', 'fit', 'all', 'reset']) {
    await page.locator(`#view-${name}`).click();
    const v = await view();
    const moved = Math.hypot(...sub(v.position, before.position));
    assert.ok(moved > 1e-3, `'${name}' moved the camera by ${moved} m`);
    await checks[name](v);
    if (name !== 'sensor') assert.equal(v.fov, initial.fov);
    before = v;
  }
  assert.deepEqual(problems, []);
  await page.close();
});

test("the coverage chart's legend is outside the plot area", async () => {
  const { page, problems } = await open();
  const r = await page.evaluate(() => {
    const box = (sel) => document.querySelector(sel).getBoundingClientRect().toJSON();
    return { legend: box('#chart .legend'), plot: box('#chart .plot-area') };
  });
  assert.ok(r.legend.bottom <= r.plot.top, `legend ${JSON.stringify(r.legend)} overlaps the plot ${JSON.stringify(r.plot)}`);
  assert.ok(r.legend.width > 50, 'the legend is drawn');
  assert.deepEqual(problems, []);
  await page.close();
});

test('the PNG button downloads a PNG of the view', async () => {
  const { page, problems } = await open();
  const [download] = await Promise.all([page.waitForEvent('download'), page.locator('#save-png').click()]);
  assert.equal(download.suggestedFilename(), 'vantage-scan-003.png');
  const file = join(shotDir, 'saved-view.png');
  await download.saveAs(file);
  const png = readFileSync(file);
  assert.deepEqual([...png.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a], 'PNG signature');
  assert.equal(png.toString('latin1', 12, 16), 'IHDR');
  const size = await page.evaluate(() => { const c = document.querySelector('#view canvas'); return [c.width, c.height]; });
  assert.deepEqual([png.readUInt32BE(16), png.readUInt32BE(20)], size, 'the PNG has the view canvas size');
  assert.equal(png.toString('latin1', png.length - 8, png.length - 4), 'IEND');
  assert.ok(png.length > 20000, `PNG of ${png.length} bytes`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('the URL keeps the view: a link reopens the same scan, camera, layers and settings', async () => {
  const { page, problems } = await open();
  await hook(page, () => window.__vantageViewer.setScan(2));
  await page.locator('#view-top').click();
  await page.locator('#layer-cloud').uncheck();
  await page.locator('#layer-edges').check();
  await page.locator('#setting-voxelOpacity').fill('0.6');
  await page.waitForFunction(() => {
    const p = new URLSearchParams(location.search);
    return p.get('scan') === '2' && p.get('voxel') === '0.6' && !p.get('layers').split(',').includes('cloud');
  });
  const url = page.url();
  assert.match(url, /quality=low/, 'other parameters are kept');
  const want = { view: await hook(page, () => window.__vantageViewer.view()),
    counts: await hook(page, () => window.__vantageViewer.counts()),
    settings: await hook(page, () => window.__vantageViewer.settings()) };
  await page.close();
  const again = await browser.newPage();
  await again.goto(url);
  await again.waitForFunction(() => window.__vantageViewer?.ready || window.__vantageViewer?.error, null, { timeout: 30000 });
  for (const p of [again]) {
    assert.equal(await hook(p, () => window.__vantageViewer.scan), 2);
    const v = await hook(p, () => window.__vantageViewer.view());
    near(v.position, want.view.position, 1e-3, 'camera position');
    near(v.target, want.view.target, 1e-3, 'camera target');
    assert.deepEqual(await hook(p, () => window.__vantageViewer.counts()), want.counts, 'the same layers drawn');
    assert.equal((await hook(p, () => window.__vantageViewer.counts())).cloudPoints, 0);
    assert.deepEqual(await hook(p, () => window.__vantageViewer.settings()), want.settings);
    assert.equal(await p.locator('#layer-edges').isChecked(), true);
  }
  await again.close();
  assert.deepEqual(problems, []);
});
