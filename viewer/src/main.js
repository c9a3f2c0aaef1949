// The Vantage run viewer: loads a run folder (docs/run-format.md) and shows it scan by scan.
// The run's location comes from the URL: index.html?run=URL (relative or absolute), default run/.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { parsePly, parseVgrd, classifyGrid, parseVtre, topVertices, VOXEL_WBOX_BIT } from './formats.js';
import { drawCoverageChart } from './chart.js';

const params = new URLSearchParams(window.location.search);

const TOP_FRACTION = 0.01;     // the "best" tree vertices: the top 1 % by score
const CACHE_SCANS = 12;        // grids and trees kept in memory
const PLAY_PERIOD_MS = 900;

// Colours of the paper's figure 2 (occupied blue, unknown yellow, visible unknown pink).
const COLORS = {
  occupied: 0x2f6fe0, unknown: 0xf2d13a, visible: 0xff5fae,
  tree: 0xffffff, best: 0xff2a2a, path: 0xff8c1a, frustum: 0x7cf0ff,
  table: 0x8a6a4f, floor: 0x3a404c, object: 0xc9ccd3, robot: 0xb9bec8,
};

// --- where the run lives ------------------------------------------------------------------


let runParam = params.get('run') || 'run/';
if (!runParam.endsWith('/')) runParam += '/';
const runBase = new URL(runParam, window.location.href);
const runUrl = (rel) => new URL(rel, runBase).href;
const scanDir = (n) => `scans/${String(n).padStart(3, '0')}/`;

async function fetchBuffer(rel) {
  const res = await fetch(runUrl(rel));
  if (!res.ok) throw new Error(`${runUrl(rel)}: HTTP ${res.status}`);
  return res.arrayBuffer();
}
async function fetchJson(rel) {
  const res = await fetch(runUrl(rel));
  if (!res.ok) throw new Error(`${runUrl(rel)}: HTTP ${res.status}`);
  return res.json();
}

/** A promise cache with least-recently-used eviction. */
class Cache {
  constructor(limit) { this.limit = limit; this.map = new Map(); }
  get(key, make) {
    let p = this.map.get(key);
    if (p) { this.map.delete(key); this.map.set(key, p); return p; }
    p = make();
    p.catch(() => this.map.delete(key));
    this.map.set(key, p);
    while (this.map.size > this.limit) this.map.delete(this.map.keys().next().value);
    return p;
  }
}

// --- three.js scene -----------------------------------------------------------------------

const view = document.getElementById('view');
// ?quality=low: no antialiasing and pixel ratio 1 (software WebGL, slow machines, tests).
const lowQuality = params.get('quality') === 'low';
const renderer = new THREE.WebGLRenderer({ antialias: !lowQuality, preserveDrawingBuffer: true });
renderer.setPixelRatio(lowQuality ? 1 : Math.min(window.devicePixelRatio || 1, 2));
renderer.setClearColor(0x1b1f27);
view.appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.fog = null;
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 200);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = false;

scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x3a3028, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
sun.position.set(2.5, -3, 5);
scene.add(sun);
const fill = new THREE.DirectionalLight(0xffffff, 0.5);
fill.position.set(-3, 2, 2);
scene.add(fill);

const layers = {};   // name -> THREE.Object3D (its .visible is the toggle)
let renderQueued = false;
function requestRender() {
  if (renderQueued) return;
  renderQueued = true;
  requestAnimationFrame(() => { renderQueued = false; renderer.render(scene, camera); });
}
controls.addEventListener('change', requestRender);

function resize() {
  const w = view.clientWidth || 1, h = view.clientHeight || 1;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  requestRender();
}
window.addEventListener('resize', resize);

const v3 = (a) => new THREE.Vector3(a[0], a[1], a[2]);
/** [x, y, z, qx, qy, qz, qw] to position + quaternion of `obj`. */
function setPose(obj, p) {
  obj.position.set(p[0], p[1], p[2]);
  obj.quaternion.set(p[3], p[4], p[5], p[6]).normalize();
}

// --- static scene: floor, table, object -------------------------------------------------------

function buildStatic(run) {
  const sc = run.scene || {};
  const ws = sc.workspace;
  const group = new THREE.Group();
  const size = ws ? Math.max(ws.max[0] - ws.min[0], ws.max[1] - ws.min[1], 2) * 1.4 : 6;
  const cx = ws ? (ws.min[0] + ws.max[0]) / 2 : 0, cy = ws ? (ws.min[1] + ws.max[1]) / 2 : 0;
  if (sc.floor !== false) {
    const floor = new THREE.Mesh(new THREE.PlaneGeometry(size, size),
      new THREE.MeshLambertMaterial({ color: COLORS.floor }));
    floor.position.set(cx, cy, -0.001);
    group.add(floor);
  }
  const grid = new THREE.GridHelper(size, Math.round(size / 0.25), 0x5a6273, 0x474e5c);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(cx, cy, 0.0005);
  group.add(grid);
  if (sc.table_box) {
    const { min, max } = sc.table_box;
    const box = new THREE.Mesh(new THREE.BoxGeometry(max[0] - min[0], max[1] - min[1], max[2] - min[2]),
      new THREE.MeshLambertMaterial({ color: COLORS.table }));
    box.position.set((min[0] + max[0]) / 2, (min[1] + max[1]) / 2, (min[2] + max[2]) / 2);
    group.add(box);
  }
  if (sc.object_box) {
    const { min, max } = sc.object_box;
    const b = new THREE.Box3(v3(min), v3(max));
    const helper = new THREE.Box3Helper(b, 0x6b7386);
    layers.wbox = helper;
    group.add(helper);
  }
  scene.add(group);
}

async function loadObject(run) {
  const rel = run.scene?.object_mesh || 'object.ply';
  const ply = parsePly(await fetchBuffer(rel), rel);
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.BufferAttribute(ply.positions, 3));
  if (ply.indices) geom.setIndex(new THREE.BufferAttribute(ply.indices, 1));
  geom.computeVertexNormals();
  const mat = new THREE.MeshLambertMaterial({ color: COLORS.object,
    transparent: true, opacity: 0.55, depthWrite: false, side: THREE.DoubleSide });
  const mesh = ply.indices ? new THREE.Mesh(geom, mat)
    : new THREE.Points(geom, new THREE.PointsMaterial({ color: COLORS.object, size: 2, sizeAttenuation: false }));
  mesh.renderOrder = 2;
  mesh.visible = layers.object.visible;
  layers.object.add(mesh);
  stats.objectTriangles = ply.indices ? ply.indices.length / 3 : 0;
  requestRender();
}

// --- robot ----------------------------------------------------------------------------------

function geometryOf(g) {
  switch (g.type) {
    case 'box': return new THREE.BoxGeometry(...g.size);
    case 'sphere': return new THREE.SphereGeometry(g.radius, 24, 16);
    case 'cylinder': return new THREE.CylinderGeometry(g.radius, g.radius, g.length, 28).rotateX(Math.PI / 2);
    // `length`: the straight part between the two hemispheres, along local z.
    case 'capsule': return new THREE.CapsuleGeometry(g.radius, g.length, 8, 20).rotateX(Math.PI / 2);
    default: return null;
  }
}

function buildRobot(robot) {
  const group = layers.robot;
  const mat = new THREE.MeshPhongMaterial({ color: COLORS.robot, shininess: 60, specular: 0x444444 });
  const links = [];
  let meshes = 0;
  for (const link of robot.links || []) {
    const lg = new THREE.Group();
    lg.name = link.name;
    for (const g of link.geometry || []) {
      const geom = geometryOf(g);
      if (!geom) { console.warn(`robot.json: link '${link.name}': geometry type '${g.type}' is not drawn`); continue; }
      const m = new THREE.Mesh(geom, mat);
      if (g.origin) setPose(m, g.origin);
      lg.add(m);
      meshes++;
    }
    lg.visible = false;   // until a scan gives its pose
    group.add(lg);
    links.push(lg);
  }
  return { links, meshes };
}

// --- per-scan layers ------------------------------------------------------------------------

const unitBox = new THREE.BoxGeometry(1, 1, 1);
function makeVoxelMesh(name, capacity) {
  const opts = {
    occupied: { color: COLORS.occupied },
    unknown: { color: COLORS.unknown, transparent: true, opacity: 0.4, depthWrite: false },
    visible: { color: COLORS.visible, transparent: true, opacity: 0.85 },
  }[name];
  const mesh = new THREE.InstancedMesh(unitBox, new THREE.MeshLambertMaterial(opts), Math.max(1, capacity));
  mesh.count = 0;
  mesh.frustumCulled = false;
  mesh.renderOrder = name === 'unknown' ? 3 : 1;
  mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  return mesh;
}
const voxelMeshes = { occupied: null, unknown: null, visible: null };

function setVoxels(name, centres, size) {
  const n = centres.length / 3;
  let mesh = voxelMeshes[name];
  if (!mesh || mesh.instanceMatrix.count < n) {
    const capacity = Math.max(n, mesh ? mesh.instanceMatrix.count * 2 : 0);
    if (mesh) { layers[name].remove(mesh); mesh.material.dispose(); mesh.dispose(); }
    mesh = makeVoxelMesh(name, capacity);
    voxelMeshes[name] = mesh;
    layers[name].add(mesh);
  }
  const a = mesh.instanceMatrix.array;
  for (let i = 0; i < n; i++) {
    const o = 16 * i;
    a[o] = size; a[o + 1] = 0; a[o + 2] = 0; a[o + 3] = 0;
    a[o + 4] = 0; a[o + 5] = size; a[o + 6] = 0; a[o + 7] = 0;
    a[o + 8] = 0; a[o + 9] = 0; a[o + 10] = size; a[o + 11] = 0;
    a[o + 12] = centres[3 * i]; a[o + 13] = centres[3 * i + 1]; a[o + 14] = centres[3 * i + 2]; a[o + 15] = 1;
  }
  mesh.count = n;
  mesh.instanceMatrix.needsUpdate = true;
  mesh.instanceMatrix.clearUpdateRanges?.();
}

// The cloud: one buffer holding scans 1..K (in order) for the largest K loaded; the draw range
// shows scans 1..N.
const cloud = {
  points: null, builtScans: 0, prefix: [0],
};
function scanColor(scan, total) {
  const c = new THREE.Color();
  c.setHSL(((scan - 1) / Math.max(1, total)) * 0.85, 0.75, 0.55);
  return c;
}
function rebuildCloud(scans) {
  const total = scans.reduce((s, p) => s + p.positions.length / 3, 0);
  const pos = new Float32Array(total * 3);
  const col = new Float32Array(total * 3);
  const prefix = [0];
  let o = 0;
  scans.forEach((p, i) => {
    pos.set(p.positions, o * 3);
    const c = scanColor(i + 1, Math.max(runData.iterations.length, runData.config?.recon?.max_scans || 0));
    const n = p.positions.length / 3;
    for (let k = 0; k < n; k++) { col[3 * (o + k)] = c.r; col[3 * (o + k) + 1] = c.g; col[3 * (o + k) + 2] = c.b; }
    o += n;
    prefix.push(o);
  });
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geom.setAttribute('color', new THREE.BufferAttribute(col, 3));
  if (!cloud.points) {
    cloud.points = new THREE.Points(geom, new THREE.PointsMaterial({ size: 0.008, vertexColors: true }));
    cloud.points.frustumCulled = false;
    layers.cloud.add(cloud.points);
  } else {
    cloud.points.geometry.dispose();
    cloud.points.geometry = geom;
  }
  cloud.builtScans = scans.length;
  cloud.prefix = prefix;
}

// The tree: all vertices (white), the best ones (red), the chosen one (a red ring), the chosen
// path (a line), and optionally the edges child-parent.
const treeLayer = {
  all: new THREE.Points(new THREE.BufferGeometry(),
    new THREE.PointsMaterial({ color: COLORS.tree, size: 3, sizeAttenuation: false, transparent: true, opacity: 0.85 })),
  best: new THREE.Points(new THREE.BufferGeometry(),
    new THREE.PointsMaterial({ color: COLORS.best, size: 7, sizeAttenuation: false })),
  chosen: new THREE.Mesh(new THREE.SphereGeometry(0.025, 20, 14), new THREE.MeshBasicMaterial({ color: COLORS.best })),
  path: new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: COLORS.path })),
  pathDots: new THREE.Points(new THREE.BufferGeometry(),
    new THREE.PointsMaterial({ color: COLORS.path, size: 5, sizeAttenuation: false })),
  edges: new THREE.LineSegments(new THREE.BufferGeometry(),
    new THREE.LineBasicMaterial({ color: 0x8d96a8, transparent: true, opacity: 0.35 })),
};
for (const o of Object.values(treeLayer)) o.frustumCulled = false;

function setGeometry(obj, positions) {
  obj.geometry.dispose();
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  obj.geometry = g;
}

function showTree(tree) {
  const n = tree ? tree.n : 0;
  setGeometry(treeLayer.all, tree ? tree.positions : new Float32Array(0));
  // Large trees: smaller, fainter dots so that the best ones and the path stand out.
  treeLayer.all.material.size = n > 5000 ? 2 : 3;
  treeLayer.all.material.opacity = n > 5000 ? 0.55 : 0.85;
  const top = tree ? topVertices(tree.scores, TOP_FRACTION) : [];
  const bp = new Float32Array(top.length * 3);
  top.forEach((v, i) => bp.set(tree.positions.subarray(3 * v, 3 * v + 3), 3 * i));
  setGeometry(treeLayer.best, bp);
  setGeometry(treeLayer.path, tree ? tree.path : new Float32Array(0));
  setGeometry(treeLayer.pathDots, tree ? tree.path : new Float32Array(0));
  let e = 0;
  const edges = new Float32Array(n * 6);
  for (let i = 0; i < n; i++) {
    const p = tree.parents[i];
    if (p < 0 || p >= n) continue;
    edges.set(tree.positions.subarray(3 * i, 3 * i + 3), 6 * e);
    edges.set(tree.positions.subarray(3 * p, 3 * p + 3), 6 * e + 3);
    e++;
  }
  setGeometry(treeLayer.edges, edges.subarray(0, 6 * e));
  if (tree && tree.best >= 0) {
    treeLayer.chosen.position.set(...tree.positions.subarray(3 * tree.best, 3 * tree.best + 3));
    treeLayer.chosen.visible = true;
  } else {
    treeLayer.chosen.visible = false;
  }
  stats.treeVertices = n;
  stats.bestVertices = top.length;
  stats.pathVertices = tree ? tree.m : 0;
  stats.treeEdges = e;
}

// The sensor frustum at the scan's sensor pose: looks along the sensor's +x axis.
const frustum = new THREE.Group();
function buildFrustum(run) {
  const s = run.sensor || run.config?.sensor || {};
  const fh = s.fov_h ?? 0.77, fv = s.fov_v ?? 0.61;
  const near = s.min_range ?? 0.4;
  // Drawn to the range at which scans are integrated (map.max_range) when the config has it.
  const mapRange = run.config?.map?.max_range ?? run.config?.['map.max_range'];
  const far = Math.min(mapRange ?? s.max_range ?? 2, s.max_range ?? Infinity);
  const corners = (d) => [[d, d * Math.tan(fh / 2), d * Math.tan(fv / 2)], [d, -d * Math.tan(fh / 2), d * Math.tan(fv / 2)],
    [d, -d * Math.tan(fh / 2), -d * Math.tan(fv / 2)], [d, d * Math.tan(fh / 2), -d * Math.tan(fv / 2)]];
  const N = corners(near), F = corners(far);
  const seg = [];
  for (let i = 0; i < 4; i++) {
    const j = (i + 1) % 4;
    seg.push(...N[i], ...N[j], ...F[i], ...F[j], ...N[i], ...F[i]);
  }
  const lines = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: COLORS.frustum }));
  lines.geometry.setAttribute('position', new THREE.Float32BufferAttribute(seg, 3));
  const rays = [];
  for (const c of N) rays.push(0, 0, 0, ...c);
  const apex = new THREE.LineSegments(new THREE.BufferGeometry(),
    new THREE.LineBasicMaterial({ color: COLORS.frustum, transparent: true, opacity: 0.45 }));
  apex.geometry.setAttribute('position', new THREE.Float32BufferAttribute(rays, 3));
  // Faint far face and sides.
  const tri = [];
  for (let i = 0; i < 4; i++) {
    const j = (i + 1) % 4;
    tri.push(...N[i], ...F[i], ...F[j], ...N[i], ...F[j], ...N[j]);
  }
  const sides = new THREE.Mesh(new THREE.BufferGeometry(), new THREE.MeshBasicMaterial({ color: COLORS.frustum,
    transparent: true, opacity: 0.07, depthWrite: false, side: THREE.DoubleSide }));
  sides.geometry.setAttribute('position', new THREE.Float32BufferAttribute(tri, 3));
  const axes = new THREE.AxesHelper(0.12);
  frustum.add(lines, apex, sides, axes);
  frustum.visible = false;
  layers.frustum.add(frustum);
}

// --- UI: layers, figures, chart -------------------------------------------------------------

const LAYER_DEFS = [
  ['object', 'object mesh', COLORS.object, true],
  ['robot', 'robot', COLORS.robot, true],
  ['occupied', 'occupied voxels', COLORS.occupied, true],
  ['unknown', 'unknown voxels', COLORS.unknown, true],
  ['visible', 'visible unknown voxels', COLORS.visible, true],
  ['wboxOnly', 'voxels inside W_box only', null, true],
  ['cloud', 'object cloud P_obj (by scan)', null, true],
  ['tree', 'tree vertices (sensor positions)', COLORS.tree, true],
  ['best', `best vertices (top ${TOP_FRACTION * 100} %) + chosen`, COLORS.best, true],
  ['path', 'chosen path', COLORS.path, true],
  ['frustum', 'sensor frustum', COLORS.frustum, true],
  ['edges', 'tree edges', 0x8d96a8, false],
];

const stats = { objectTriangles: 0, treeVertices: 0, bestVertices: 0, pathVertices: 0, treeEdges: 0 };
const ui = {
  slider: document.getElementById('scan-slider'), label: document.getElementById('scan-label'),
  play: document.getElementById('play'), status: document.getElementById('status'),
  figures: document.getElementById('figures'), chart: document.getElementById('chart'),
  layers: document.getElementById('layers'), overlay: document.getElementById('overlay'), countEls: {},
};

function hex(c) { return `#${c.toString(16).padStart(6, '0')}`; }

function buildLayerUi() {
  for (const [name, label, color, on] of LAYER_DEFS) {
    const row = document.createElement('label');
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.checked = on;
    box.dataset.layer = name;
    box.id = `layer-${name}`;
    row.appendChild(box);
    const sw = document.createElement('span');
    sw.className = 'swatch';
    if (name === 'cloud') sw.style.background = 'linear-gradient(90deg,#e0483e,#e8d13a,#4fd18b,#4a90e2,#b05ae0)';
    else if (color !== null) sw.style.background = hex(color);
    else sw.style.visibility = 'hidden';
    row.appendChild(sw);
    row.appendChild(document.createTextNode(label));
    const cnt = document.createElement('span');
    cnt.className = 'count';
    row.appendChild(cnt);
    ui.countEls[name] = cnt;
    ui.layers.appendChild(row);
    box.addEventListener('change', () => {
      if (name === 'wboxOnly') { wboxOnly = box.checked; showScan(state.scan); return; }
      layers[name].visible = box.checked;
      updateCountsUi();
      requestRender();
    });
  }
}
let wboxOnly = true;

function fmt(v, digits, unit = '') {
  return Number.isFinite(v) ? `${v.toFixed(digits)}${unit}` : '–';
}

function updateFigures(it) {
  const rows = it ? [
    ['coverage', fmt(it.coverage * 100, 1, ' %')],
    ['dc', fmt(it.coverage_increment * 100, 2, ' %')],
    ['voxel coverage', fmt(it.voxel_coverage * 100, 1, ' %')],
    ['t_plan', fmt(it.t_plan_s, 2, ' s')],
    ['t_mov', fmt(it.t_move_s, 2, ' s')],
    ['t_update', fmt(it.t_update_s, 3, ' s')],
    ['dc/dt', fmt(it.efficiency, 3, ' /s')],
    ['path length', fmt(it.path_length, 3)],
    ['utility (best)', fmt(it.best_utility, 4)],
    ['unknown volume', fmt(it.unknown_volume_m3 * 1000, 2, ' dm³')],
    ['points added', Number.isFinite(it.points_added) ? String(it.points_added) : '–'],
    ['ICP fitness', fmt(it.registration?.fitness, 3)],
    ['planner', it.planner ? `${it.planner.status ?? '–'}${Number.isFinite(it.planner.vertices) ? `, ${it.planner.vertices} vertices` : ''}` : '–'],
  ] : [];
  ui.figures.textContent = '';
  for (const [k, v] of rows) {
    const cell = document.createElement('div');
    cell.className = k === 'planner' ? 'figure wide' : 'figure';
    const a = document.createElement('span'); a.className = 'key'; a.textContent = k;
    const b = document.createElement('span'); b.className = 'value'; b.textContent = v;
    b.dataset.figure = k;
    cell.append(a, b);
    ui.figures.appendChild(cell);
  }
  ui.overlay.textContent = it
    ? `scan ${it.scan ?? state.scan} / ${runData.iterations.length} · coverage ${fmt(it.coverage * 100, 1, ' %')}`
    : '';
}

function counts() {
  const drawn = (name) => (layers[name].visible && voxelMeshes[name] ? voxelMeshes[name].count : 0);
  const cloudCount = cloud.points && layers.cloud.visible ? cloud.prefix[Math.min(state.scan, cloud.builtScans)] : 0;
  return {
    occupied: drawn('occupied'),
    unknown: drawn('unknown'),
    visible: drawn('visible'),
    cloudPoints: cloudCount,
    treeVertices: layers.tree.visible ? stats.treeVertices : 0,
    bestVertices: layers.best.visible ? stats.bestVertices : 0,
    chosen: layers.best.visible && treeLayer.chosen.visible ? 1 : 0,
    pathVertices: layers.path.visible ? stats.pathVertices : 0,
    treeEdges: layers.edges.visible ? stats.treeEdges : 0,
    robotMeshes: layers.robot.visible ? robotInfo.links.filter((l) => l.visible)
      .reduce((s, l) => s + l.children.length, 0) : 0,
    objectTriangles: layers.object.visible ? stats.objectTriangles : 0,
    frustum: layers.frustum.visible && frustum.visible ? 1 : 0,
  };
}

function updateCountsUi() {
  const c = counts();
  const set = (name, v) => { if (ui.countEls[name]) ui.countEls[name].textContent = v ? String(v) : ''; };
  set('occupied', c.occupied); set('unknown', c.unknown); set('visible', c.visible);
  set('cloud', c.cloudPoints); set('tree', c.treeVertices); set('best', c.bestVertices);
  set('path', c.pathVertices); set('edges', c.treeEdges);
}

// --- loading and showing scans --------------------------------------------------------------

let runData = null;
let robotInfo = { links: [], meshes: 0 };
const gridCache = new Cache(CACHE_SCANS);
const treeCache = new Cache(CACHE_SCANS);
const pointsCache = new Cache(100000);
const state = { scan: 0, tree: null, token: 0, pending: null };

const loadGrid = (n) => gridCache.get(n, async () => parseVgrd(await fetchBuffer(`${scanDir(n)}grid.vgrd`), `${scanDir(n)}grid.vgrd`));
const loadPoints = (n) => pointsCache.get(n, async () => parsePly(await fetchBuffer(`${scanDir(n)}points.ply`), `${scanDir(n)}points.ply`));
function hasTree(n) {
  // The first scan has no tree; a scan whose planner record is missing has none either.
  const it = runData.iterations[n - 1];
  return n > 1 && it && it.planner !== undefined;
}
const loadTree = (n) => treeCache.get(n, async () => {
  if (!hasTree(n)) return null;
  const res = await fetch(runUrl(`${scanDir(n)}tree.vtre`));
  if (res.status === 404) return null;
  if (!res.ok) throw new Error(`${runUrl(`${scanDir(n)}tree.vtre`)}: HTTP ${res.status}`);
  return parseVtre(await res.arrayBuffer(), `${scanDir(n)}tree.vtre`);
});

function setStatus(text, error = false) {
  ui.status.textContent = text;
  ui.status.className = error ? 'muted error' : 'muted';
}

/** Shows scan n (1-based); resolves when it is drawn (or superseded by a later call). */
async function showScan(n) {
  const total = runData.iterations.length;
  n = Math.max(1, Math.min(total, Math.round(n)));
  const token = ++state.token;
  ui.slider.value = String(n);
  ui.label.textContent = `scan ${n} / ${total}`;
  setStatus(`loading scan ${n}…`);
  try {
    const pointScans = Array.from({ length: n }, (_, i) => loadPoints(i + 1));
    const t0 = performance.now();
    const [grid, tree, ...pts] = await Promise.all([loadGrid(n), loadTree(n), ...pointScans]);
    if (token !== state.token) return;
    const t1 = performance.now();
    const it = runData.iterations[n - 1];
    // A grid without any W_box cell: the filter would hide everything, so it is not applied.
    grid.hasWbox ??= grid.cells.some((c) => (c & VOXEL_WBOX_BIT) !== 0);
    const classes = classifyGrid(grid, wboxOnly && grid.hasWbox);
    const size = grid.resolution * 0.9;
    setVoxels('occupied', classes.occupied, size);
    setVoxels('unknown', classes.unknown, size);
    setVoxels('visible', classes.visible, size);
    if (cloud.builtScans < n) rebuildCloud(pts);
    cloud.points.geometry.setDrawRange(0, cloud.prefix[n]);
    showTree(tree);
    state.tree = tree;
    // Robot and sensor at this scan's state.
    robotInfo.links.forEach((l, i) => {
      const p = it.link_poses?.[i];
      l.visible = Array.isArray(p) && p.length === 7;
      if (l.visible) setPose(l, p);
    });
    if (Array.isArray(it.sensor_pose) && it.sensor_pose.length === 7) {
      setPose(frustum, it.sensor_pose);
      frustum.visible = true;
    } else {
      frustum.visible = false;
    }
    state.scan = n;
    updateFigures(it);
    drawCoverageChart(ui.chart, runData.iterations, n, (s) => showScan(s));
    updateCountsUi();
    setStatus(`${runData.summary?.status ?? ''} · ${total} scans · ${grid.nx}×${grid.ny}×${grid.nz} grid, ${grid.resolution} m` +
      (grid.hasWbox ? '' : ' · no cell has the W_box bit: all cells drawn'));
    requestRender();
    state.timing = { load_ms: t1 - t0, draw_ms: performance.now() - t1 };
    prefetch(n);
  } catch (err) {
    if (token !== state.token) return;
    console.error(err);
    setStatus(String(err.message || err), true);
  }
}

function prefetch(n) {
  const total = runData.iterations.length;
  const next = n + 1;
  if (next <= total) {
    loadGrid(next).catch(() => {});
    loadTree(next).catch(() => {});
  }
  // The cloud of every scan is small next to the grids: fetch them all in the background.
  for (let s = 1; s <= total; s++) loadPoints(s).catch(() => {});
}

// Playing: advance one scan at a time, each drawn before the next starts.
let playing = false;
async function play() {
  playing = !playing;
  ui.play.textContent = playing ? '❚❚' : '▶';
  const total = runData.iterations.length;
  if (playing && state.scan >= total) await showScan(1);
  while (playing) {
    await new Promise((r) => setTimeout(r, PLAY_PERIOD_MS));
    if (!playing) break;
    if (state.scan >= total) { playing = false; ui.play.textContent = '▶'; break; }
    await showScan(state.scan + 1);
    if (state.scan >= total) { playing = false; ui.play.textContent = '▶'; }
  }
}

function frameCamera(run) {
  const box = new THREE.Box3();
  const sc = run.scene || {};
  if (sc.table_box) box.union(new THREE.Box3(v3(sc.table_box.min), v3(sc.table_box.max)));
  if (sc.object_box) box.union(new THREE.Box3(v3(sc.object_box.min), v3(sc.object_box.max)));
  for (const it of run.iterations || []) {
    for (const p of it.link_poses || []) box.expandByPoint(v3(p));
    if (it.sensor_pose) box.expandByPoint(v3(it.sensor_pose));
  }
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
  const target = sc.object_box
    ? new THREE.Box3(v3(sc.object_box.min), v3(sc.object_box.max)).getCenter(new THREE.Vector3())
    : box.getCenter(new THREE.Vector3());
  // Distance so that the box's bounding sphere around the target fits the vertical field of view.
  let radius = 0;
  for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y]) for (const z of [box.min.z, box.max.z]) {
    radius = Math.max(radius, target.distanceTo(new THREE.Vector3(x, y, z)));
  }
  const fov = THREE.MathUtils.degToRad(camera.fov);
  const dist = Math.max(0.5, (radius / Math.sin(fov / 2)) * 0.95);
  const az = THREE.MathUtils.degToRad(-60), el = THREE.MathUtils.degToRad(38);
  camera.position.set(target.x + dist * Math.cos(el) * Math.cos(az), target.y + dist * Math.cos(el) * Math.sin(az),
    target.z + dist * Math.sin(el));
  camera.near = dist / 200;
  camera.far = dist * 50;
  camera.updateProjectionMatrix();
  controls.target.copy(target);
  controls.update();
}

async function main() {
  for (const [name] of LAYER_DEFS) {
    if (name === 'wboxOnly') continue;
    const g = new THREE.Group();
    g.name = name;
    layers[name] = g;
    scene.add(g);
  }
  layers.tree.add(treeLayer.all);
  layers.best.add(treeLayer.best, treeLayer.chosen);
  layers.path.add(treeLayer.path, treeLayer.pathDots);
  layers.edges.add(treeLayer.edges);
  layers.edges.visible = false;
  buildLayerUi();
  document.getElementById('run-name').textContent = runBase.href;
  resize();

  runData = await fetchJson('run.json');
  if (runData.format !== 'vantage-run') throw new Error(`${runUrl('run.json')}: format '${runData.format}', expected 'vantage-run'`);
  if (!Array.isArray(runData.iterations) || runData.iterations.length === 0) {
    throw new Error(`${runUrl('run.json')}: no iterations yet`);
  }
  const robotRel = typeof runData.robot?.links === 'string' ? runData.robot.links : 'robot.json';
  const [robot] = await Promise.all([
    fetchJson(robotRel),
  ]);
  buildStatic(runData);
  robotInfo = buildRobot(robot);
  buildFrustum(runData);
  frameCamera(runData);
  const objectLoad = loadObject(runData).catch((err) => { console.error(err); });

  const total = runData.iterations.length;
  ui.slider.max = String(total);
  ui.slider.addEventListener('input', () => showScan(Number(ui.slider.value)));
  ui.play.addEventListener('click', play);
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== 'range') return;
    if (e.key === 'ArrowRight') { e.preventDefault(); showScan(state.scan + 1); }
    if (e.key === 'ArrowLeft') { e.preventDefault(); showScan(state.scan - 1); }
  });
  const first = Number(params.get('scan')) || total;
  await Promise.all([showScan(first), objectLoad]);
  renderer.render(scene, camera);   // the first frame compiles the shaders: ready means drawn
  hook.ready = true;
  if (runData.summary?.status === 'running') followRun();
}

// A run still being written: re-read run.json (written last after each scan) every few seconds
// and add its new scans; the view follows them when it was at the last scan.
function followRun() {
  const timer = setInterval(async () => {
    let next;
    try {
      const res = await fetch(runUrl('run.json'), { cache: 'no-store' });
      if (!res.ok) return;
      next = await res.json();
    } catch { return; }
    const old = runData.iterations.length;
    const atEnd = state.scan === old;
    if (Array.isArray(next.iterations) && next.iterations.length > old) {
      runData.iterations = next.iterations;
      runData.summary = next.summary;
      ui.slider.max = String(next.iterations.length);
      if (atEnd && !playing) showScan(next.iterations.length);
      else drawCoverageChart(ui.chart, runData.iterations, state.scan, (s) => showScan(s));
    }
    if (next.summary?.status !== 'running') { runData.summary = next.summary; clearInterval(timer); }
  }, 3000);
}

// Test hook: lets a browser test drive the viewer and check what each layer draws.
const hook = {
  ready: false,
  error: null,
  get scan() { return state.scan; },
  get scans() { return runData ? runData.iterations.length : 0; },
  setScan: (n) => showScan(n),
  counts,
  /** Milliseconds of the last shown scan: waiting for its files, building its layers. */
  get timing() { return state.timing; },
  render: () => renderer.render(scene, camera),
};
window.__vantageViewer = hook;

main().catch((err) => {
  hook.error = String(err.message || err);
  console.error(err);
  setStatus(hook.error, true);
});
