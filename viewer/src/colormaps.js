// Continuous colour maps as polynomial fits (Google's Turbo; matplotlib's viridis), t in [0, 1].
// No three.js here: the maps are used for vertex colours, CSS gradients and the PNG's keys.

const clamp01 = (t) => (t < 0 ? 0 : t > 1 ? 1 : t);

function poly(c, t) {
  let v = c[c.length - 1];
  for (let i = c.length - 2; i >= 0; i--) v = c[i] + t * v;
  return v < 0 ? 0 : v > 1 ? 1 : v;
}

// Turbo (Mikhailov 2019), the polynomial approximation published with it.
const TURBO = [
  [0.13572138, 4.61539260, -42.66032258, 132.13108234, -152.94239396, 59.28637943],
  [0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604],
  [0.10667330, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973],
];
// viridis (matplotlib), a degree-6 fit.
const VIRIDIS = [
  [0.2777273272234177, 0.1050930431085774, -0.3308618287255563, -4.634230498983486, 6.228269936347081,
    4.776384997670288, -5.435455855934631],
  [0.005407344544966578, 1.404613529898575, 0.214847559468213, -5.799100973351585, 14.17993336680509,
    -13.74514537774601, 4.645852612178535],
  [0.3340998053353061, 1.384590162594685, 0.09509516302823659, -19.33244095627987, 56.69055260068105,
    -65.35303263337234, 26.3124352495832],
];

/** Turbo at t in [0, 1] as [r, g, b] in [0, 1]. */
export function turbo(t) {
  t = clamp01(t);
  return [poly(TURBO[0], t), poly(TURBO[1], t), poly(TURBO[2], t)];
}

/** viridis at t in [0, 1] as [r, g, b] in [0, 1]. */
export function viridis(t) {
  t = clamp01(t);
  return [poly(VIRIDIS[0], t), poly(VIRIDIS[1], t), poly(VIRIDIS[2], t)];
}

// The cloud's scans use Turbo from cyan to red: its two ends are near black (they would vanish
// against the dark background) and its blue end is the occupied voxels' colour.
export const SCAN_T0 = 0.27, SCAN_T1 = 0.92;

/** Colour of scan `scan` (1-based) of `total` on the cloud's scan map. */
export function scanColor(scan, total) {
  const u = total <= 1 ? 0 : (scan - 1) / (total - 1);
  return turbo(SCAN_T0 + (SCAN_T1 - SCAN_T0) * clamp01(u));
}

/** Colour of a tree vertex score on the score map: `lo` dark violet, `hi` yellow. */
export function scoreColor(score, lo, hi) {
  return viridis(hi > lo ? (score - lo) / (hi - lo) : 1);
}

/** `rgb(...)` of a colour in [0, 1]. */
export const css = (c) => `rgb(${Math.round(c[0] * 255)}, ${Math.round(c[1] * 255)}, ${Math.round(c[2] * 255)})`;

/** A CSS linear-gradient of `map` (a function of u in [0, 1]), left to right. */
export function cssGradient(map, stops = 16) {
  const parts = [];
  for (let i = 0; i <= stops; i++) parts.push(`${css(map(i / stops))} ${((100 * i) / stops).toFixed(1)}%`);
  return `linear-gradient(90deg, ${parts.join(', ')})`;
}
