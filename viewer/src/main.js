// The Vantage run viewer: loads a run folder (docs/run-format.md) and shows it scan by scan.
// The run's location comes from the URL: index.html?run=URL (relative or absolute), default run/.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { parsePly, parseVgrd, classifyGrid, parseVtre, topVertices, VOXEL_WBOX_BIT } from './formats.js';
import { drawCoverageChart } from './chart.js';
import { scanColor, scoreColor, viridis, cssGradient } from './colormaps.js';
import { readViewState, writeViewState } from './viewstate.js';
import { makeAxes } from './axes.js';

const params = new URLSearchParams(window.location.search);

const TOP_FRACTION = 0.01;     // the "best" tree vertices: the top 1 % by score
const CACHE_SCANS = 12;        // grids and trees kept in memory
const PLAY_PERIOD_MS = 900;
// Defaults of the view controls (the URL may override them, see viewstate.js).
const DEFAULT_FOV = 40;            // degrees, vertical
const DEFAULT_VIEW_DIR = [-60, 30]; // azimuth, elevation of the default view (degrees)
const FIT_MARGIN = 0.92;           // the fitted box spans at most this fraction of the frame
const DEFAULTS = { voxelOpacity: 0.35, pointSizeMm: 4, treeOpacity: 0.3 };
const urlState = readViewState(params);
const settings = {
  voxelOpacity: urlState.voxelOpacity ?? DEFAULTS.voxelOpacity,
  pointSizeMm: urlState.pointSizeMm ?? DEFAULTS.pointSizeMm,
  treeOpacity: urlState.treeOpacity ?? DEFAULTS.treeOpacity,
};

// Colours of the paper's figure 2 (occupied blue, unknown yellow, visible unknown pink).
const COLORS = {
  occupied: 0x2f6fe0, unknown: 0xf2d13a, visible: 0xff5fae,
  tree: 0xffffff, best: 0xff2a2a, path: 0xff8c1a, frustum: 0x7cf0ff,
  table: 0x8a6a4f, floor: 0x3a404c, object: 0xc9ccd3, robot: 0xb9bec8, robotSpheres: 0xe8a33d,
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
// A 2-D layer over the 3-D view for the scale bar and the colour keys (drawn into a saved PNG too).
const hud = document.createElement('canvas');
hud.id = 'hud';
view.appendChild(hud);

const scene = new THREE.Scene();
scene.fog = null;
const camera = new THREE.PerspectiveCamera(DEFAULT_FOV, 1, 0.01, 200);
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
  requestAnimationFrame(() => { renderQueued = false; renderFrame(); });
}
function renderFrame() {
  renderer.render(scene, camera);
  drawHud();
}
controls.addEventListener('change', () => { requestRender(); scheduleUrlUpdate(); });

function resize() {
  const w = view.clientWidth || 1, h = view.clientHeight || 1;
  renderer.setSize(w, h, false);
  hud.width = renderer.domElement.width;
  hud.height = renderer.domElement.height;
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
  const group = layers.scene;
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
    layers.wbox.add(new THREE.Box3Helper(b, 0x6b7386));
  }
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
  layers.object.add(mesh);
  stats.objectTriangles = ply.indices ? ply.indices.length / 3 : 0;
  geom.computeBoundingBox();
  if (!geom.boundingBox.isEmpty()) objectBox = geom.boundingBox.clone();
  requestRender();
}

// --- robot ----------------------------------------------------------------------------------

// Robot meshes (robot.json `mesh` entries, written by vantage as PLY), each fetched once.
const robotMeshCache = new Map();
function loadRobotMesh(rel) {
  if (!robotMeshCache.has(rel)) {
    robotMeshCache.set(rel, fetchBuffer(rel).then((buf) => {
      const ply = parsePly(buf, rel);
      const geom = new THREE.BufferGeometry();
      geom.setAttribute('position', new THREE.BufferAttribute(ply.positions, 3));
      if (ply.indices) geom.setIndex(new THREE.BufferAttribute(ply.indices, 1));
      geom.computeVertexNormals();
      return geom;
    }));
  }
  return robotMeshCache.get(rel);
}

function geometryOf(g) {
  switch (g.type) {
    // Filled in when the file has arrived (buildRobot waits for it).
    case 'mesh': return typeof g.file === 'string' ? new THREE.BufferGeometry() : null;
    case 'box': return new THREE.BoxGeometry(...g.size);
    case 'sphere': return new THREE.SphereGeometry(g.radius, 24, 16);
    case 'cylinder': return new THREE.CylinderGeometry(g.radius, g.radius, g.length, 28).rotateX(Math.PI / 2);
    // `length`: the straight part between the two hemispheres, along local z.
    case 'capsule': return new THREE.CapsuleGeometry(g.radius, g.length, 8, 20).rotateX(Math.PI / 2);
    default: return null;
  }
}

/** One link's shapes as a group (in the link frame); `loads` collects the mesh files awaited. */
function linkGroup(name, shapes, defaultMat, loads) {
  const lg = new THREE.Group();
  lg.name = name;
  for (const g of shapes) {
    const geom = geometryOf(g);
    if (!geom) { console.warn(`robot.json: link '${name}': geometry type '${g.type}' is not drawn`); continue; }
    const c = Array.isArray(g.color) && g.color.length === 4 ? g.color : null;
    const mat = c ? new THREE.MeshPhongMaterial({ color: new THREE.Color().setRGB(c[0], c[1], c[2], THREE.SRGBColorSpace), shininess: 60,
      specular: 0x444444, transparent: c[3] < 1, opacity: c[3], side: THREE.DoubleSide }) : defaultMat;
    const m = new THREE.Mesh(geom, mat);
    if (g.origin) setPose(m, g.origin);
    if (g.type === 'mesh') {
      loads.push(loadRobotMesh(g.file).then((loaded) => { m.geometry = loaded; })
        .catch((err) => console.warn(`robot.json: link '${name}': ${err.message || err}`)));
    }
    lg.add(m);
  }
  lg.visible = false;   // until a scan gives its pose
  return lg;
}

/** The spheres that stand for a link's collision meshes in the collision checker. */
function sphereGroup(name, shapes, mat) {
  const lg = new THREE.Group();
  lg.name = name;
  for (const g of shapes) {
    if (g.type !== 'mesh' || !Array.isArray(g.spheres)) continue;
    const frame = new THREE.Group();
    if (g.origin) setPose(frame, g.origin);
    for (const [x, y, z, r] of g.spheres) {
      const m = new THREE.Mesh(new THREE.SphereGeometry(r, 16, 10), mat);
      m.position.set(x, y, z);
      frame.add(m);
    }
    lg.add(frame);
  }
  lg.visible = false;
  return lg;
}

/**
 * The robot: each link's own visual geometry (URDF <visual>: meshes, boxes, cylinders, spheres, in
 * their colours), or its collision geometry when it has none; and, on a layer of its own, the
 * spheres that approximate its collision meshes.
 */
async function buildRobot(robot) {
  const mat = new THREE.MeshPhongMaterial({ color: COLORS.robot, shininess: 60, specular: 0x444444, side: THREE.DoubleSide });
  const sphereMat = new THREE.MeshLambertMaterial({ color: COLORS.robotSpheres, transparent: true, opacity: 0.35, depthWrite: false });
  const links = [];
  const spheres = [];
  const loads = [];
  for (const link of robot.links || []) {
    const shapes = Array.isArray(link.visual) && link.visual.length ? link.visual : (link.geometry || []);
    const lg = linkGroup(link.name, shapes, mat, loads);
    layers.robot.add(lg);
    links.push(lg);
    const sg = sphereGroup(link.name, link.geometry || [], sphereMat);
    layers.robotSpheres.add(sg);
    spheres.push(sg);
  }
  await Promise.all(loads);
  return { links, spheres, meshes: links.reduce((n, l) => n + l.children.length, 0) };
}

// --- per-scan layers ------------------------------------------------------------------------

const unitBox = new THREE.BoxGeometry(1, 1, 1);
// Voxels are translucent and write no depth, and are drawn before the mesh and the cloud, so
// that the cloud inside them keeps its colours and the mesh shows through. The opacity control
// scales the three classes together (unknown fainter); at 1 the
// occupied voxels are solid.
function voxelOpacity(name, o) {
  if (name === 'occupied') return o;
  return name === 'unknown' ? 0.6 * o : o;
}
function styleVoxelMaterial(name, mat) {
  const a = voxelOpacity(name, settings.voxelOpacity);
  mat.opacity = a;
  mat.transparent = a < 0.99;
  mat.depthWrite = !mat.transparent;
  mat.needsUpdate = true;
}
function makeVoxelMesh(name, capacity) {
  const mat = new THREE.MeshLambertMaterial({ color: COLORS[name] });
  styleVoxelMaterial(name, mat);
  const mesh = new THREE.InstancedMesh(unitBox, mat, Math.max(1, capacity));
  mesh.count = 0;
  mesh.frustumCulled = false;
  mesh.renderOrder = 1;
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
/** The number of scans the cloud's colour map spans: the run's planned maximum when known. */
const scanSpan = () => Math.max(runData.iterations.length, runData.config?.recon?.max_scans || 0);
function rebuildCloud(scans) {
  const total = scans.reduce((s, p) => s + p.positions.length / 3, 0);
  const pos = new Float32Array(total * 3);
  const col = new Float32Array(total * 3);
  const prefix = [0];
  let o = 0;
  scans.forEach((p, i) => {
    pos.set(p.positions, o * 3);
    const c = new THREE.Color().setRGB(...scanColor(i + 1, scanSpan()), THREE.SRGBColorSpace);
    const n = p.positions.length / 3;
    for (let k = 0; k < n; k++) { col[3 * (o + k)] = c.r; col[3 * (o + k) + 1] = c.g; col[3 * (o + k) + 2] = c.b; }
    o += n;
    prefix.push(o);
  });
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geom.setAttribute('color', new THREE.BufferAttribute(col, 3));
  if (!cloud.points) {
    // Transparent (at opacity 1) only to be drawn after the voxels and the mesh.
    cloud.points = new THREE.Points(geom, new THREE.PointsMaterial({ size: settings.pointSizeMm / 1000,
      vertexColors: true, transparent: true }));
    cloud.points.frustumCulled = false;
    cloud.points.renderOrder = 4;
    layers.cloud.add(cloud.points);
  } else {
    cloud.points.geometry.dispose();
    cloud.points.geometry = geom;
  }
  cloud.builtScans = scans.length;
  cloud.prefix = prefix;
  cloud.span = scanSpan();
}

// The tree: all vertices (coloured by score, faint by default), the best ones (red), the chosen
// one (a red ball), the chosen path (a line), and optionally the edges child-parent.
const treeLayer = {
  all: new THREE.Points(new THREE.BufferGeometry(),
    new THREE.PointsMaterial({ vertexColors: true, size: 3, sizeAttenuation: false, transparent: true,
      opacity: settings.treeOpacity, depthWrite: false })),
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

treeLayer.all.renderOrder = 5;

/** Score range of a tree's finite scores, or null. */
function scoreRange(tree) {
  let lo = Infinity, hi = -Infinity;
  for (const v of tree.scores) if (Number.isFinite(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
  return lo <= hi ? { lo, hi } : null;
}

function showTree(tree) {
  const n = tree ? tree.n : 0;
  setGeometry(treeLayer.all, tree ? tree.positions : new Float32Array(0));
  state.scoreRange = tree ? scoreRange(tree) : null;
  if (tree) {
    const col = new Float32Array(3 * n);
    const { lo, hi } = state.scoreRange ?? { lo: 0, hi: 0 };
    const c = new THREE.Color();
    for (let i = 0; i < n; i++) {
      const v = tree.scores[i];
      c.setRGB(...(Number.isFinite(v) ? scoreColor(v, lo, hi) : [0.5, 0.5, 0.5]), THREE.SRGBColorSpace);
      col[3 * i] = c.r; col[3 * i + 1] = c.g; col[3 * i + 2] = c.b;
    }
    treeLayer.all.geometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
  }
  // Large trees: smaller dots so that the best ones and the path stand out.
  treeLayer.all.material.size = n > 5000 ? 2 : 3;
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

// The layer panel: groups of [name, label, swatch, on by default]; a swatch is a colour, a
// colour map ('scan', 'score', 'axes') or null. Sliders follow their group.
const LAYER_GROUPS = [
  ['Scene', [
    ['scene', 'floor and table', COLORS.table, true],
    ['wbox', 'W_box outline', 0x6b7386, true],
    ['object', 'object mesh', COLORS.object, true],
    ['robot', 'robot', COLORS.robot, true],
    ['robotSpheres', 'robot collision spheres (of meshes)', COLORS.robotSpheres, false],
    ['axes', 'world axes (ticks 0.1 m)', 'axes', true],
  ]],
  ['Voxels', [
    ['occupied', 'occupied', COLORS.occupied, true],
    ['unknown', 'unknown', COLORS.unknown, true],
    ['visible', 'visible unknown', COLORS.visible, true],
    ['wboxOnly', 'inside W_box only', null, true],
  ], ['voxelOpacity', 'opacity', 0, 1, 0.05, (v) => v.toFixed(2)]],
  ['Cloud', [
    ['cloud', 'object cloud P_obj (by scan)', 'scan', true],
  ], ['pointSizeMm', 'point size', 1, 15, 0.5, (v) => `${v} mm`]],
  ['Planner', [
    ['tree', 'tree vertices (by score)', 'score', true],
    ['best', `best vertices (top ${TOP_FRACTION * 100} %) + chosen`, COLORS.best, true],
    ['path', 'chosen path', COLORS.path, true],
    ['edges', 'tree edges', 0x8d96a8, false],
    ['frustum', 'sensor frustum', COLORS.frustum, true],
  ], ['treeOpacity', 'tree opacity', 0, 1, 0.05, (v) => v.toFixed(2)]],
];
const LAYER_DEFS = LAYER_GROUPS.flatMap(([, defs]) => defs);

const stats = { objectTriangles: 0, treeVertices: 0, bestVertices: 0, pathVertices: 0, treeEdges: 0 };
const ui = {
  slider: document.getElementById('scan-slider'), label: document.getElementById('scan-label'),
  play: document.getElementById('play'), status: document.getElementById('status'),
  figures: document.getElementById('figures'), chart: document.getElementById('chart'),
  layers: document.getElementById('layers'), overlay: document.getElementById('overlay'), countEls: {},
  sliders: {},
};

function hex(c) { return `#${c.toString(16).padStart(6, '0')}`; }
const SWATCHES = {
  scan: cssGradient((u) => scanColor(1 + 99 * u, 100)),
  score: cssGradient(viridis),
  axes: 'linear-gradient(90deg, #ff5a4f 33%, #4fd16a 33% 66%, #4f8dff 66%)',
};

/** Applies a slider's value to the scene. */
function applySetting(key) {
  if (key === 'voxelOpacity') {
    for (const [name, mesh] of Object.entries(voxelMeshes)) if (mesh) styleVoxelMaterial(name, mesh.material);
  } else if (key === 'pointSizeMm') {
    if (cloud.points) cloud.points.material.size = settings.pointSizeMm / 1000;
  } else if (key === 'treeOpacity') {
    treeLayer.all.material.opacity = settings.treeOpacity;
  }
}

function buildLayerUi(initialLayers) {
  for (const [title, defs, sliderDef] of LAYER_GROUPS) {
    const h = document.createElement('h3');
    h.textContent = title;
    ui.layers.appendChild(h);
    // The group's slider sits on its title's line.
    for (const [name, label, color, on] of defs) {
      const row = document.createElement('label');
      const box = document.createElement('input');
      box.type = 'checkbox';
      box.checked = initialLayers ? initialLayers.includes(name) : on;
      box.dataset.layer = name;
      box.id = `layer-${name}`;
      row.appendChild(box);
      const sw = document.createElement('span');
      sw.className = 'swatch';
      if (typeof color === 'string') { sw.style.background = SWATCHES[color]; sw.classList.add('wide'); }
      else if (color !== null) sw.style.background = hex(color);
      else sw.style.visibility = 'hidden';
      row.appendChild(sw);
      row.appendChild(document.createTextNode(label));
      const cnt = document.createElement('span');
      cnt.className = 'count';
      row.appendChild(cnt);
      ui.countEls[name] = cnt;
      ui.layers.appendChild(row);
      if (name === 'wboxOnly') wboxOnly = box.checked;
      else layers[name].visible = box.checked;
      box.addEventListener('change', () => {
        scheduleUrlUpdate();
        if (name === 'wboxOnly') { wboxOnly = box.checked; showScan(state.scan); return; }
        layers[name].visible = box.checked;
        updateCountsUi();
        requestRender();
      });
    }
    if (sliderDef) {
      const [key, label, min, max, step, show] = sliderDef;
      const row = document.createElement('label');
      row.className = 'slider';
      h.appendChild(row);
      const input = document.createElement('input');
      Object.assign(input, { type: 'range', min, max, step, value: settings[key], id: `setting-${key}` });
      const out = document.createElement('span');
      out.className = 'count';
      out.textContent = show(settings[key]);
      row.append(document.createTextNode(label), input, out);
      ui.sliders[key] = input;
      input.addEventListener('input', () => {
        settings[key] = Number(input.value);
        out.textContent = show(settings[key]);
        applySetting(key);
        requestRender();
        scheduleUrlUpdate();
      });
    }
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
    robotSpheres: layers.robotSpheres.visible ? robotInfo.spheres.filter((l) => l.visible)
      .reduce((s, l) => s + l.children.reduce((n, f) => n + f.children.length, 0), 0) : 0,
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
let robotInfo = { links: [], spheres: [], meshes: 0 };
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
    for (const groups of [robotInfo.links, robotInfo.spheres]) {
      groups.forEach((l, i) => {
        const p = it.link_poses?.[i];
        l.visible = Array.isArray(p) && p.length === 7;
        if (l.visible) setPose(l, p);
      });
    }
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
    scheduleUrlUpdate();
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

// --- camera: the default view and the presets --------------------------------------------------

// The object's bounding box: the mesh's once loaded, else the scene's object box (W_box).
let objectBox = null;
function fallbackObjectBox(run) {
  const ob = run.scene?.object_box;
  return ob ? new THREE.Box3(v3(ob.min), v3(ob.max)) : new THREE.Box3(new THREE.Vector3(-0.5, -0.5, 0), new THREE.Vector3(0.5, 0.5, 1));
}
const boxCorners = (b) => [0, 1, 2, 3, 4, 5, 6, 7].map((i) => new THREE.Vector3(
  i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z));

function placeCamera(position, target, fov = DEFAULT_FOV) {
  camera.fov = fov;
  camera.position.copy(position);
  const dist = position.distanceTo(target);
  camera.near = Math.max(0.002, dist / 300);
  camera.far = Math.max(50, dist * 60);
  camera.updateProjectionMatrix();
  controls.target.copy(target);
  controls.update();
  requestRender();
  scheduleUrlUpdate();
}

/**
 * Looks at the centre of `box` along -`dir` (dir: from the target to the camera) from the
 * nearest distance at which every corner of the box is inside FIT_MARGIN of the frame.
 */
function fitBox(box, dir) {
  const target = box.getCenter(new THREE.Vector3());
  const d = dir.clone().normalize();
  const f = d.clone().negate();
  const up = Math.abs(f.z) > 0.999 ? new THREE.Vector3(0, 1, 0) : new THREE.Vector3(0, 0, 1);
  const r = new THREE.Vector3().crossVectors(f, up).normalize();
  const u = new THREE.Vector3().crossVectors(r, f);
  const tanV = Math.tan(THREE.MathUtils.degToRad(DEFAULT_FOV) / 2) * FIT_MARGIN;
  const tanH = tanV * camera.aspect;
  let dist = 0;
  for (const c of boxCorners(box)) {
    const rel = c.clone().sub(target);
    const z = rel.dot(f);
    dist = Math.max(dist, Math.abs(rel.dot(r)) / tanH - z, Math.abs(rel.dot(u)) / tanV - z);
  }
  dist = Math.max(dist, 0.05);
  placeCamera(target.clone().addScaledVector(d, dist), target);
}

function dirFromAngles(azDeg, elDeg) {
  const az = THREE.MathUtils.degToRad(azDeg), el = THREE.MathUtils.degToRad(elDeg);
  return new THREE.Vector3(Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el));
}

/** The whole scene: table, W_box, every robot and sensor pose of the run. */
function sceneBox(run) {
  const box = fallbackObjectBox(run);
  const sc = run.scene || {};
  if (sc.table_box) box.union(new THREE.Box3(v3(sc.table_box.min), v3(sc.table_box.max)));
  for (const it of run.iterations || []) {
    for (const p of it.link_poses || []) box.expandByPoint(v3(p));
    if (it.sensor_pose) box.expandByPoint(v3(it.sensor_pose));
  }
  return box;
}

const PRESETS = {
  /** The default view: the object's box from the front left, above. */
  reset: () => fitBox(objectBox, dirFromAngles(...DEFAULT_VIEW_DIR)),
  /** The object's box from the current direction. */
  fit: () => fitBox(objectBox, camera.position.clone().sub(controls.target)),
  /** Everything: table, robot and sensor at every scan. */
  all: () => fitBox(sceneBox(runData), dirFromAngles(...DEFAULT_VIEW_DIR)),
  /** From above (x right, y up on screen). */
  top: () => fitBox(objectBox, new THREE.Vector3(0, -1e-3, 1)),
  /** From -y, looking along +y (x right, z up). */
  front: () => fitBox(objectBox, new THREE.Vector3(0, -1, 0)),
  /** From the sensor at this scan, along its +x axis, with its vertical field of view. */
  sensor: () => {
    const p = runData.iterations[state.scan - 1]?.sensor_pose;
    if (!Array.isArray(p) || p.length !== 7) return false;
    const pos = v3(p);
    const q = new THREE.Quaternion(p[3], p[4], p[5], p[6]).normalize();
    const fwd = new THREE.Vector3(1, 0, 0).applyQuaternion(q);
    const centre = objectBox.getCenter(new THREE.Vector3());
    const dist = Math.max(0.3, centre.clone().sub(pos).dot(fwd));
    const fovV = runData.sensor?.fov_v ?? runData.config?.sensor?.fov_v ?? 0.61;
    placeCamera(pos, pos.clone().addScaledVector(fwd, dist), THREE.MathUtils.radToDeg(fovV));
    return true;
  },
};

function buildViewButtons() {
  const box = document.getElementById('view-buttons');
  const titles = { reset: 'the default view', fit: 'fit the object from this direction', all: 'the whole scene',
    top: 'from above', front: 'from -y', sensor: 'from the sensor at this scan' };
  for (const name of Object.keys(PRESETS)) {
    const b = document.createElement('button');
    b.type = 'button';
    b.id = `view-${name}`;
    b.textContent = name;
    b.title = titles[name];
    b.addEventListener('click', () => PRESETS[name]());
    box.appendChild(b);
  }
  document.getElementById('save-png').addEventListener('click', () => savePng());
}

// --- the HUD: scale bar and colour keys ----------------------------------------------------------

/** The scale bar's length (metres) and pixels at the orbit target's depth, for `heightPx`. */
function scaleBar(heightPx, maxPx) {
  const dist = camera.position.distanceTo(controls.target);
  const pxPerM = heightPx / (2 * dist * Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2));
  const nice = [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10];
  let metres = nice[0];
  for (const m of nice) if (m * pxPerM <= maxPx) metres = m;
  return { metres, px: metres * pxPerM, pxPerM };
}
const fmtLength = (m) => (m < 1 ? `${Number((m * 100).toFixed(1))} cm` : `${m} m`);
function fmtScore(v) {
  const a = Math.abs(v);
  return a === 0 ? '0' : a >= 100 ? v.toFixed(0) : a >= 1 ? v.toFixed(2) : v.toPrecision(2);
}

/** What the HUD shows now (also the test hook's `keys()`). */
function hudContent() {
  const k = hud.width / (view.clientWidth || 1);
  const out = { scale: layers.axes?.visible ? { ...scaleBar(hud.height || 1, 140 * k) } : null, cloud: null, tree: null };
  if (runData && layers.cloud?.visible && state.scan > 0) out.cloud = { scans: cloud.span ?? scanSpan(), current: state.scan };
  if (layers.tree?.visible && state.scoreRange && stats.treeVertices > 0) out.tree = { ...state.scoreRange };
  return out;
}

/** Draws the scale bar (bottom left) and the keys (bottom right) into a 2-D context. */
function drawHudInto(g, W, H, k) {
  const c = hudContent();
  g.save();
  g.font = `${12 * k}px system-ui, sans-serif`;
  g.textBaseline = 'alphabetic';
  const panel = (x, y, w, h) => { g.fillStyle = 'rgba(17, 20, 26, 0.8)'; g.fillRect(x, y, w, h); };
  if (c.scale) {
    const x = 14 * k, y = H - 16 * k, w = c.scale.px;
    panel(x - 8 * k, y - 26 * k, w + 16 * k + 90 * k, 36 * k);
    g.strokeStyle = '#e6e8ec'; g.lineWidth = 2 * k;
    g.beginPath();
    g.moveTo(x, y - 6 * k); g.lineTo(x, y); g.lineTo(x + w, y); g.lineTo(x + w, y - 6 * k);
    g.stroke();
    g.fillStyle = '#e6e8ec';
    g.fillText(`${fmtLength(c.scale.metres)} at the view centre`, x, y - 10 * k);
  }
  const bars = [];
  if (c.cloud) {
    bars.push({ title: 'cloud: scan', map: (u) => scanColor(1 + u * (c.cloud.scans - 1), c.cloud.scans),
      lo: '1', hi: String(c.cloud.scans), mark: c.cloud.scans > 1 ? (c.cloud.current - 1) / (c.cloud.scans - 1) : 0 });
  }
  if (c.tree) bars.push({ title: 'tree vertex: score', map: viridis, lo: fmtScore(c.tree.lo), hi: fmtScore(c.tree.hi) });
  const bw = 180 * k, bh = 10 * k, rowH = 40 * k;
  bars.forEach((b, i) => {
    const x = W - bw - 22 * k, y = H - (bars.length - i) * rowH - 6 * k;
    panel(x - 10 * k, y, bw + 20 * k, rowH - 4 * k);
    g.fillStyle = '#e6e8ec';
    g.textAlign = 'left';
    g.fillText(b.title, x, y + 13 * k);
    for (let p = 0; p < bw; p++) {
      const col = b.map(p / (bw - 1));
      g.fillStyle = `rgb(${col.map((v) => Math.round(v * 255)).join(',')})`;
      g.fillRect(x + p, y + 17 * k, 1.5, bh);
    }
    g.fillStyle = '#9aa3b2';
    g.fillText(b.lo, x, y + 17 * k + bh + 10 * k);
    g.textAlign = 'right';
    g.fillText(b.hi, x + bw, y + 17 * k + bh + 10 * k);
    g.textAlign = 'left';
    if (b.mark !== undefined) {   // the scan shown
      const mx = Math.min(x + bw - 2 * k, Math.max(x, x + b.mark * bw - k));
      g.fillStyle = '#11141a';
      g.fillRect(mx - k, y + 15 * k, 4 * k, bh + 4 * k);
      g.fillStyle = '#ffffff';
      g.fillRect(mx, y + 16 * k, 2 * k, bh + 2 * k);
    }
  });
  g.restore();
}
function drawHud() {
  const g = hud.getContext('2d');
  g.clearRect(0, 0, hud.width, hud.height);
  drawHudInto(g, hud.width, hud.height, hud.width / (view.clientWidth || 1));
}

// --- saving a picture and the view ---------------------------------------------------------------

/** The view as a PNG: the 3-D canvas, the HUD and the caption. Resolves to the Blob. */
async function savePng() {
  renderFrame();
  const src = renderer.domElement;
  const c = document.createElement('canvas');
  c.width = src.width; c.height = src.height;
  const g = c.getContext('2d');
  g.drawImage(src, 0, 0);
  g.drawImage(hud, 0, 0);
  const k = src.width / (view.clientWidth || 1);
  const caption = ui.overlay.textContent;
  if (caption) {
    g.font = `${15 * k}px system-ui, sans-serif`;
    const w = g.measureText(caption).width;
    g.fillStyle = 'rgba(17, 20, 26, 0.8)';
    g.fillRect(14 * k, 12 * k, w + 20 * k, 28 * k);
    g.fillStyle = '#e6e8ec';
    g.fillText(caption, 24 * k, 31 * k);
  }
  const blob = await new Promise((ok) => c.toBlob(ok, 'image/png'));
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = `vantage-scan-${String(state.scan).padStart(3, '0')}.png`;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  return blob;
}

/** The view state now, as written to the URL. */
function viewState() {
  const t = controls.target, p = camera.position;
  return {
    scan: state.scan,
    cam: [p.x, p.y, p.z, t.x, t.y, t.z],
    fov: camera.fov,
    layers: LAYER_DEFS.map(([name]) => name).filter((name) => document.getElementById(`layer-${name}`)?.checked),
    voxelOpacity: settings.voxelOpacity, pointSizeMm: settings.pointSizeMm, treeOpacity: settings.treeOpacity,
  };
}
let urlTimer = null;
let urlSyncOn = false;   // from the first drawn scan on
function scheduleUrlUpdate() {
  if (!urlSyncOn || urlTimer) return;
  urlTimer = setTimeout(() => {
    urlTimer = null;
    const p = writeViewState(new URLSearchParams(window.location.search), viewState());
    history.replaceState(null, '', `${window.location.pathname}?${p}`);
  }, 150);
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
  buildLayerUi(urlState.layers);
  buildViewButtons();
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
  robotInfo = await buildRobot(robot);
  buildFrustum(runData);
  objectBox = fallbackObjectBox(runData);
  layers.axes.add(makeAxes({ length: 1, tick: 0.1 }));
  // The default view frames the object's mesh, so it is loaded first (it is small).
  await loadObject(runData).catch((err) => { console.error(err); });
  if (urlState.cam) {
    const c = urlState.cam;
    placeCamera(new THREE.Vector3(c[0], c[1], c[2]), new THREE.Vector3(c[3], c[4], c[5]), urlState.fov ?? DEFAULT_FOV);
  } else {
    PRESETS.reset();
  }

  const total = runData.iterations.length;
  ui.slider.max = String(total);
  ui.slider.addEventListener('input', () => showScan(Number(ui.slider.value)));
  ui.play.addEventListener('click', play);
  window.addEventListener('keydown', (e) => {
    // ←/→ step the scans, except in a control of their own (the settings' sliders, boxes).
    if (e.target instanceof HTMLInputElement && e.target !== ui.slider) return;
    if (e.key === 'ArrowRight') { e.preventDefault(); showScan(state.scan + 1); }
    if (e.key === 'ArrowLeft') { e.preventDefault(); showScan(state.scan - 1); }
  });
  const first = urlState.scan ?? total;
  await showScan(first);
  renderFrame();   // the first frame compiles the shaders: ready means drawn
  urlSyncOn = true;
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
  render: renderFrame,
  /** Camera position, orbit target (metres) and vertical field of view (degrees). */
  view: () => ({ position: camera.position.toArray(), target: controls.target.toArray(), fov: camera.fov }),
  /** The object's box corners in normalised device coordinates. */
  objectBoxNdc: () => boxCorners(objectBox).map((c) => c.project(camera).toArray()),
  objectBox: () => ({ min: objectBox.min.toArray(), max: objectBox.max.toArray() }),
  preset: (name) => PRESETS[name](),
  settings: () => ({ ...settings }),
  viewState,
  /** The scale bar and the colour keys drawn over the view. */
  keys: hudContent,
  /** Opacity, transparency and depth writing of a voxel class's material. */
  voxelMaterial: (name) => {
    const m = voxelMeshes[name]?.material;
    return m ? { opacity: m.opacity, transparent: m.transparent, depthWrite: m.depthWrite } : null;
  },
  treeOpacity: () => (layers.tree.visible ? treeLayer.all.material.opacity : 0),
  /** Colour (linear RGB) of tree vertex i, and of the first point of each scan of the cloud. */
  treeColor: (i) => Array.from(treeLayer.all.geometry.getAttribute('color')?.array.subarray(3 * i, 3 * i + 3) ?? []),
  cloudScanColors: () => cloud.prefix.slice(0, -1).map((o) => Array.from(cloud.points.geometry.getAttribute('color').array.subarray(3 * o, 3 * o + 3))),
  savePng: async () => (await savePng()).size,
  /** Per robot link, what is drawn: vertex count and colour (sRGB) of each shape. */
  robotShapes: () => robotInfo.links.map((l) => l.children.map((m) => ({
    vertices: m.geometry.getAttribute('position')?.count ?? 0,
    color: m.material.color.getStyle(THREE.SRGBColorSpace).match(/[\d.]+/g).slice(0, 3).map((v) => Number(v) / 255),
  }))),
};
window.__vantageViewer = hook;

main().catch((err) => {
  hook.error = String(err.message || err);
  console.error(err);
  setStatus(hook.error, true);
});
