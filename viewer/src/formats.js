// Parsers for the files of a Vantage run folder (docs/run-format.md): binary PLY, grid.vgrd and
// tree.vtre. Pure functions over ArrayBuffers, no DOM and no three.js, so node can test them.

/** Voxel class codes of grid.vgrd (bits 0-1 of a cell byte). */
export const VOXEL_FREE = 0;
export const VOXEL_UNKNOWN = 1;
export const VOXEL_OCCUPIED = 2;
/** Bit 2 of a cell byte: visible unknown voxel (an unknown voxel next to a free one). */
export const VOXEL_VISIBLE_BIT = 4;
/** Bit 3 of a cell byte: the cell lies inside W_box. */
export const VOXEL_WBOX_BIT = 8;

const PLY_TYPES = {
  char: ['getInt8', 1], int8: ['getInt8', 1],
  uchar: ['getUint8', 1], uint8: ['getUint8', 1],
  short: ['getInt16', 2], int16: ['getInt16', 2],
  ushort: ['getUint16', 2], uint16: ['getUint16', 2],
  int: ['getInt32', 4], int32: ['getInt32', 4],
  uint: ['getUint32', 4], uint32: ['getUint32', 4],
  float: ['getFloat32', 4], float32: ['getFloat32', 4],
  double: ['getFloat64', 8], float64: ['getFloat64', 8],
};

function plyType(name, what) {
  const t = PLY_TYPES[name];
  if (!t) throw new Error(`${what}: unknown PLY property type '${name}'`);
  return t;
}

/**
 * Parses a binary little-endian PLY (any property types; `vertex` with x, y, z and optional
 * red, green, blue; optional `face` with a vertex index list). Other elements are skipped when
 * their size is fixed.
 * @returns {{positions: Float32Array, colors: Uint8Array|null, indices: Uint32Array|null,
 *            vertexCount: number, faceCount: number}}
 * `indices` holds triangles (polygons are fanned).
 */
export function parsePly(buffer, name = 'PLY') {
  const bytes = new Uint8Array(buffer);
  // The header is ASCII and ends with the line "end_header".
  const head = new TextDecoder('latin1').decode(bytes.subarray(0, Math.min(bytes.length, 65536)));
  const m = /(^|\n)end_header\r?\n/.exec(head);
  const bodyStart = m ? m.index + m[0].length : -1;
  const header = m ? head.slice(0, m.index) : head;
  if (!header.startsWith('ply')) throw new Error(`${name}: not a PLY file (no 'ply' magic)`);
  if (bodyStart < 0) throw new Error(`${name}: PLY header has no 'end_header'`);

  const elements = [];
  let format = '';
  for (const raw of header.split('\n')) {
    const w = raw.trim().split(/\s+/);
    if (w[0] === 'format') format = w[1];
    else if (w[0] === 'element') elements.push({ name: w[1], count: Number(w[2]), props: [] });
    else if (w[0] === 'property') {
      const el = elements[elements.length - 1];
      if (!el) throw new Error(`${name}: PLY property before any element`);
      if (w[1] === 'list') el.props.push({ list: true, countType: w[2], itemType: w[3], name: w[4] });
      else el.props.push({ list: false, type: w[1], name: w[2] });
    }
  }
  if (format !== 'binary_little_endian') {
    throw new Error(`${name}: PLY format '${format}' is not supported (binary_little_endian only)`);
  }

  const view = new DataView(buffer, 0, bytes.length);
  let off = bodyStart;
  let positions = new Float32Array(0);
  let colors = null;
  let indices = null;
  let vertexCount = 0;
  let faceCount = 0;

  for (const el of elements) {
    if (el.name === 'vertex') {
      vertexCount = el.count;
      positions = new Float32Array(el.count * 3);
      const hasColor = ['red', 'green', 'blue'].every((c) => el.props.some((p) => p.name === c));
      if (hasColor) colors = new Uint8Array(el.count * 3);
      const layout = el.props.map((p) => {
        if (p.list) throw new Error(`${name}: list property '${p.name}' in 'vertex' is not supported`);
        const [getter, size] = plyType(p.type, name);
        const slot = { x: 0, y: 1, z: 2 }[p.name];
        const cslot = { red: 0, green: 1, blue: 2 }[p.name];
        return { getter, size, slot, cslot };
      });
      for (const axis of ['x', 'y', 'z']) {
        if (!el.props.some((p) => p.name === axis)) throw new Error(`${name}: vertex has no '${axis}' property`);
      }
      const stride = layout.reduce((s, l) => s + l.size, 0);
      if (off + stride * el.count > bytes.length) throw new Error(`${name}: file ends inside the vertex data`);
      // Fast path for the layout Vantage writes: float x, y, z [uchar r, g, b].
      const fast = layout.length >= 3 && layout[0].slot === 0 && layout[1].slot === 1 && layout[2].slot === 2 &&
        layout.slice(0, 3).every((l) => l.getter === 'getFloat32');
      for (let i = 0; i < el.count; i++) {
        let o = off + i * stride;
        if (fast) {
          positions[i * 3] = view.getFloat32(o, true);
          positions[i * 3 + 1] = view.getFloat32(o + 4, true);
          positions[i * 3 + 2] = view.getFloat32(o + 8, true);
          o += 12;
          for (let k = 3; k < layout.length; k++) {
            const l = layout[k];
            if (colors && l.cslot !== undefined) colors[i * 3 + l.cslot] = view[l.getter](o, true);
            o += l.size;
          }
        } else {
          for (const l of layout) {
            const v = view[l.getter](o, true);
            if (l.slot !== undefined) positions[i * 3 + l.slot] = v;
            else if (colors && l.cslot !== undefined) colors[i * 3 + l.cslot] = v;
            o += l.size;
          }
        }
      }
      off += stride * el.count;
    } else if (el.name === 'face') {
      faceCount = el.count;
      const tris = [];
      for (let i = 0; i < el.count; i++) {
        for (const p of el.props) {
          if (!p.list) { off += plyType(p.type, name)[1]; continue; }
          const [cg, cs] = plyType(p.countType, name);
          const [ig, is] = plyType(p.itemType, name);
          if (off + cs > bytes.length) throw new Error(`${name}: file ends inside the face data`);
          const n = view[cg](off, true);
          off += cs;
          if (off + n * is > bytes.length) throw new Error(`${name}: file ends inside the face data`);
          if (p.name === 'vertex_indices' || p.name === 'vertex_index') {
            const first = view[ig](off, true);
            for (let k = 1; k + 1 < n; k++) {
              tris.push(first, view[ig](off + k * is, true), view[ig](off + (k + 1) * is, true));
            }
          }
          off += n * is;
        }
      }
      indices = Uint32Array.from(tris);
    } else {
      if (el.props.some((p) => p.list)) break;  // cannot skip variable-size data; nothing we need follows
      off += el.count * el.props.reduce((s, p) => s + plyType(p.type, name)[1], 0);
    }
  }
  return { positions, colors, indices, vertexCount, faceCount };
}

function checkMagic(view, magic, name) {
  if (view.byteLength < 8) throw new Error(`${name}: file too short (${view.byteLength} bytes)`);
  const m = String.fromCharCode(view.getUint8(0), view.getUint8(1), view.getUint8(2), view.getUint8(3));
  if (m !== magic) throw new Error(`${name}: magic '${m}', expected '${magic}'`);
  const version = view.getUint32(4, true);
  if (version !== 1) throw new Error(`${name}: version ${version}, only version 1 is supported`);
}

/**
 * Parses grid.vgrd. Returns the grid dimensions, origin (min corner of cell 0,0,0, metres),
 * resolution (metres) and the raw cell bytes (x fastest).
 */
export function parseVgrd(buffer, name = 'grid.vgrd') {
  const view = new DataView(buffer);
  checkMagic(view, 'VGRD', name);
  if (buffer.byteLength < 48) throw new Error(`${name}: header is 48 bytes, file has ${buffer.byteLength}`);
  const nx = view.getInt32(8, true), ny = view.getInt32(12, true), nz = view.getInt32(16, true);
  if (nx < 0 || ny < 0 || nz < 0) throw new Error(`${name}: negative grid size ${nx} x ${ny} x ${nz}`);
  const origin = [view.getFloat64(20, true), view.getFloat64(28, true), view.getFloat64(36, true)];
  const resolution = view.getFloat64(44, true);
  const n = nx * ny * nz;
  if (buffer.byteLength < 52 + n) {
    throw new Error(`${name}: ${nx} x ${ny} x ${nz} cells need ${52 + n} bytes, file has ${buffer.byteLength}`);
  }
  return { nx, ny, nz, origin, resolution, cells: new Uint8Array(buffer, 52, n) };
}

/**
 * Sorts the cells of a parsed grid into the drawn classes and returns their centres.
 * Classes are disjoint: `unknown` excludes visible-unknown cells, which go to `visible`.
 * @param {boolean} wboxOnly keep only cells with the W_box bit
 * @returns {{occupied: Float32Array, unknown: Float32Array, visible: Float32Array}} xyz triples
 */
export function classifyGrid(grid, wboxOnly) {
  const { nx, ny, nz, origin, resolution: r, cells } = grid;
  const count = [0, 0, 0];
  const kind = (c) => {
    if (wboxOnly && !(c & VOXEL_WBOX_BIT)) return -1;
    const cls = c & 3;
    if (cls === VOXEL_OCCUPIED) return 0;
    if (cls === VOXEL_UNKNOWN) return (c & VOXEL_VISIBLE_BIT) ? 2 : 1;
    return -1;
  };
  for (let i = 0; i < cells.length; i++) {
    const k = kind(cells[i]);
    if (k >= 0) count[k]++;
  }
  const out = count.map((c) => new Float32Array(c * 3));
  const fill = [0, 0, 0];
  let i = 0;
  for (let z = 0; z < nz; z++) {
    const cz = origin[2] + (z + 0.5) * r;
    for (let y = 0; y < ny; y++) {
      const cy = origin[1] + (y + 0.5) * r;
      for (let x = 0; x < nx; x++, i++) {
        const k = kind(cells[i]);
        if (k < 0) continue;
        const a = out[k];
        const f = fill[k];
        a[f] = origin[0] + (x + 0.5) * r;
        a[f + 1] = cy;
        a[f + 2] = cz;
        fill[k] = f + 3;
      }
    }
  }
  return { occupied: out[0], unknown: out[1], visible: out[2] };
}

/** Parses tree.vtre (see docs/run-format.md). */
export function parseVtre(buffer, name = 'tree.vtre') {
  const view = new DataView(buffer);
  checkMagic(view, 'VTRE', name);
  if (buffer.byteLength < 24) throw new Error(`${name}: header is 24 bytes, file has ${buffer.byteLength}`);
  const n = view.getUint32(8, true);
  const dim = view.getUint32(12, true);
  const best = view.getInt32(16, true);
  const m = view.getUint32(20, true);
  const need = 24 + 12 * n + 4 * n + 4 * n + 12 * m + 4 * n * dim;
  if (buffer.byteLength < need) {
    throw new Error(`${name}: n=${n}, dim=${dim}, m=${m} need ${need} bytes, file has ${buffer.byteLength}`);
  }
  if (best < -1 || best >= n) throw new Error(`${name}: best vertex ${best} outside [-1, ${n})`);
  let off = 24;
  // Copy out (offsets need not be 4-byte aligned relative to the buffer in general).
  const f32 = (count) => {
    const a = new Float32Array(count);
    for (let i = 0; i < count; i++, off += 4) a[i] = view.getFloat32(off, true);
    return a;
  };
  const positions = f32(3 * n);
  const scores = f32(n);
  const parents = new Int32Array(n);
  for (let i = 0; i < n; i++, off += 4) parents[i] = view.getInt32(off, true);
  const path = f32(3 * m);
  const states = f32(n * dim);
  return { n, dim, best, m, positions, scores, parents, path, states };
}

/**
 * Indices of the best-scored vertices: the top `fraction` of all vertices by score (at least
 * one when there is any vertex with a finite score), highest first.
 */
export function topVertices(scores, fraction) {
  const n = scores.length;
  if (n === 0) return [];
  const k = Math.max(1, Math.ceil(n * fraction));
  const idx = Array.from({ length: n }, (_, i) => i).filter((i) => Number.isFinite(scores[i]));
  idx.sort((a, b) => scores[b] - scores[a] || a - b);
  return idx.slice(0, k);
}
