// Screenshots of a run in the viewer, for documents and reports.
// Usage: node scripts/screenshot.mjs RUN_DIR OUT_PREFIX [SCAN ...]
// Writes OUT_PREFIX-scan-N.png (1280 x 960: the whole side panel) for each scan given (default: the
// first and the last), at the default view.
// Needs `npm run build` and Debian's chromium (CHROMIUM overrides /usr/bin/chromium).
import { mkdtempSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { startServer } from '../serve.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const [runDir, prefix, ...scanArgs] = process.argv.slice(2);
if (!runDir || !prefix) {
  console.error('usage: node scripts/screenshot.mjs RUN_DIR OUT_PREFIX [SCAN ...]');
  process.exit(2);
}
if (!existsSync(join(runDir, 'run.json'))) {
  console.error(`${runDir}: no run.json (not a run folder)`);
  process.exit(2);
}
const dist = resolve(here, '..', 'dist');
const server = await startServer({ root: dist, mounts: { '/run/': resolve(runDir) } });
const userDataDir = mkdtempSync(join(tmpdir(), 'vantage-shot-'));
const browser = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  viewport: { width: 1280, height: 960 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
let status = 0;
try {
  const page = await browser.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(server.url);
  await page.waitForFunction(() => window.__vantageViewer?.ready || window.__vantageViewer?.error, null, { timeout: 60000 });
  const total = await page.evaluate(() => window.__vantageViewer.scans);
  const scans = scanArgs.length ? scanArgs.map(Number) : [1, total];
  for (const n of scans) {
    await page.evaluate((s) => window.__vantageViewer.setScan(s), n);
    await page.waitForFunction((s) => window.__vantageViewer.scan === s && window.__vantageViewer.ready, n, { timeout: 60000 });
    await page.waitForTimeout(500);
    const out = `${prefix}-scan-${n}.png`;
    await page.screenshot({ path: out });
    console.log(`wrote ${out}`);
  }
  if (errors.length) {
    console.error(`console errors:\n${errors.join('\n')}`);
    status = 1;
  }
} finally {
  await browser.close();
  await server.close();
  rmSync(userDataDir, { recursive: true, force: true });
}
process.exit(status);
