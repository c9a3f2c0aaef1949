// A small SVG chart of surface coverage (and voxel coverage, dashed) per scan.

const NS = 'http://www.w3.org/2000/svg';

function el(name, attrs, parent) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (parent) parent.appendChild(e);
  return e;
}

/**
 * Draws the chart into `container`.
 * @param {Array<object>} iterations run.json iterations
 * @param {number} current the scan number shown (1-based)
 * @param {(scan: number) => void} onPick called when a scan's dot is clicked
 */
export function drawCoverageChart(container, iterations, current, onPick) {
  // The legend sits in a band above the plot area (T), never over the curves.
  const W = 310, H = 124, L = 32, R = 8, T = 20, B = 20;
  container.textContent = '';
  const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, role: 'img', 'aria-label': 'coverage per scan' }, container);
  const n = iterations.length;
  const xs = (i) => L + (n <= 1 ? (W - L - R) / 2 : (i * (W - L - R)) / (n - 1));
  const ys = (v) => T + (1 - Math.max(0, Math.min(1, v))) * (H - T - B);
  for (const v of [0, 0.25, 0.5, 0.75, 1]) {
    el('line', { class: 'grid', x1: L, x2: W - R, y1: ys(v), y2: ys(v) }, svg);
    el('text', { x: L - 4, y: ys(v) + 3, 'text-anchor': 'end' }, svg).textContent = `${Math.round(v * 100)}%`;
  }
  el('line', { class: 'axis', x1: L, x2: W - R, y1: ys(0), y2: ys(0) }, svg);
  el('line', { class: 'axis', x1: L, x2: L, y1: T, y2: ys(0) }, svg);
  const step = Math.max(1, Math.ceil(n / 8));
  iterations.forEach((it, i) => {
    if (i % step === 0 || i === n - 1) {
      el('text', { x: xs(i), y: H - 8, 'text-anchor': 'middle' }, svg).textContent = String(it.scan ?? i + 1);
    }
  });
  const series = (key) => iterations.map((it, i) => (Number.isFinite(it[key]) ? `${xs(i)},${ys(it[key])}` : null))
    .filter(Boolean).join(' ');
  const vox = series('voxel_coverage');
  if (vox) el('polyline', { class: 'line2', points: vox }, svg);
  el('polyline', { class: 'line', points: series('coverage') }, svg);
  iterations.forEach((it, i) => {
    if (!Number.isFinite(it.coverage)) return;
    const scan = it.scan ?? i + 1;
    const dot = el('circle', { class: scan === current ? 'dot current' : 'dot', cx: xs(i), cy: ys(it.coverage),
      r: scan === current ? 4.5 : 2.8 }, svg);
    el('title', {}, dot).textContent = `scan ${scan}: ${(it.coverage * 100).toFixed(1)} %`;
    dot.addEventListener('click', () => onPick(scan));
  });
  el('rect', { class: 'plot-area', x: L, y: T, width: W - L - R, height: H - T - B, fill: 'none' }, svg);
  const legend = el('g', { class: 'legend' }, svg);
  const ly = 8;
  el('line', { class: 'line', x1: L, x2: L + 14, y1: ly, y2: ly }, legend);
  el('text', { x: L + 18, y: ly + 3 }, legend).textContent = 'surface coverage';
  if (vox) {
    el('line', { class: 'line2', x1: L + 120, x2: L + 134, y1: ly, y2: ly }, legend);
    el('text', { x: L + 138, y: ly + 3 }, legend).textContent = 'voxel coverage';
  }
}
