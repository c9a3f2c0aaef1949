// The view state in the page URL, so that a link reopens the same view:
//   scan=N  cam=px,py,pz,tx,ty,tz (camera position and orbit target, metres)  fov=DEG
//   layers=NAME,NAME,...  (the layers shown; every other one hidden)
//   voxel=OPACITY  pt=POINT_SIZE_MM  tree=TREE_OPACITY
// Other parameters (run=, quality=) are kept as they are.

const round = (v, d) => Number(v.toFixed(d));

/** Reads the view state from URL parameters; a parameter that is absent or malformed is left out. */
export function readViewState(params) {
  const out = {};
  const num = (key, lo, hi) => {
    if (!params.has(key)) return undefined;
    const v = Number(params.get(key));
    return Number.isFinite(v) && v >= lo && v <= hi ? v : undefined;
  };
  const scan = num('scan', 1, 1e6);
  if (scan !== undefined) out.scan = Math.round(scan);
  if (params.has('cam')) {
    const c = params.get('cam').split(',').map(Number);
    if (c.length === 6 && c.every(Number.isFinite)) out.cam = c;
  }
  const fov = num('fov', 1, 170);
  if (fov !== undefined) out.fov = fov;
  if (params.has('layers')) out.layers = params.get('layers').split(',').map((s) => s.trim()).filter(Boolean);
  const voxel = num('voxel', 0, 1);
  if (voxel !== undefined) out.voxelOpacity = voxel;
  const pt = num('pt', 0.1, 100);
  if (pt !== undefined) out.pointSizeMm = pt;
  const tree = num('tree', 0, 1);
  if (tree !== undefined) out.treeOpacity = tree;
  return out;
}

/** Writes `state` into a copy of `params` (URLSearchParams) and returns it. */
export function writeViewState(params, state) {
  const p = new URLSearchParams(params);
  if (state.scan !== undefined) p.set('scan', String(state.scan));
  if (state.cam) p.set('cam', state.cam.map((v) => round(v, 4)).join(','));
  if (state.fov !== undefined) p.set('fov', String(round(state.fov, 2)));
  if (state.layers) p.set('layers', state.layers.join(','));
  if (state.voxelOpacity !== undefined) p.set('voxel', String(round(state.voxelOpacity, 2)));
  if (state.pointSizeMm !== undefined) p.set('pt', String(round(state.pointSizeMm, 1)));
  if (state.treeOpacity !== undefined) p.set('tree', String(round(state.treeOpacity, 2)));
  return p;
}
