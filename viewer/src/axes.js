// World axes with a scale: x (red), y (green), z (blue) from the world origin, a tick every
// `tick` metres and labelled lengths (the ends; the middle of x and y); the labels are sprites, so they are in a saved PNG too.

import * as THREE from 'three';

export const AXIS_COLORS = [0xff5a4f, 0x4fd16a, 0x4f8dff];

/** A text sprite of constant size on screen (`height`: a fraction of the view's half-height). */
export function textSprite(text, color = '#e6e8ec', height = 0.018) {
  const px = 48;
  const c = document.createElement('canvas');
  const g = c.getContext('2d');
  g.font = `600 ${px}px system-ui, sans-serif`;
  c.width = Math.ceil(g.measureText(text).width + 12);
  c.height = px + 12;
  g.font = `600 ${px}px system-ui, sans-serif`;
  g.textBaseline = 'middle';
  g.lineWidth = 8;
  g.strokeStyle = 'rgba(17, 20, 26, 0.85)';
  g.strokeText(text, 6, c.height / 2);
  g.fillStyle = color;
  g.fillText(text, 6, c.height / 2);
  const tex = new THREE.CanvasTexture(c);
  tex.colorSpace = THREE.SRGBColorSpace;
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, sizeAttenuation: false, transparent: true }));
  // sizeAttenuation off: the scale is a fraction of the view's height times tan(fov / 2).
  s.scale.set((height * c.width) / c.height, height, 1);
  s.renderOrder = 10;
  return s;
}

/**
 * @param {{length?: number, tick?: number, origin?: number[]}} opts metres
 * @returns {THREE.Group}
 */
export function makeAxes({ length = 1, tick = 0.1, origin = [0, 0, 0] } = {}) {
  const group = new THREE.Group();
  group.position.set(...origin);
  const pos = [], col = [];
  const t = tick * 0.25;   // half-length of a tick mark
  for (let a = 0; a < 3; a++) {
    const c = new THREE.Color(AXIS_COLORS[a]);
    const e = [0, 0, 0];
    e[a] = length;
    pos.push(0, 0, 0, ...e);
    col.push(c.r, c.g, c.b, c.r, c.g, c.b);
    // Ticks across the axis, along the next axis (x: along y, y: along x, z: along x).
    const across = a === 0 ? 1 : 0;
    const n = Math.round(length / tick);
    for (let k = 1; k <= n; k++) {
      const big = k * 2 === n || k === n;
      const p = [0, 0, 0];
      p[a] = k * tick;
      const q0 = [...p], q1 = [...p];
      q0[across] -= big ? 2 * t : t;
      q1[across] += big ? 2 * t : t;
      pos.push(...q0, ...q1);
      col.push(c.r, c.g, c.b, c.r, c.g, c.b);
    }
  }
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  geom.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
  const lines = new THREE.LineSegments(geom, new THREE.LineBasicMaterial({ vertexColors: true }));
  lines.name = 'axes-lines';
  group.add(lines);
  const fmt = (v) => `${Number(v.toFixed(3))} m`;
  ['x', 'y', 'z'].forEach((name, a) => {
    const hex = `#${AXIS_COLORS[a].toString(16).padStart(6, '0')}`;
    const end = textSprite(`${name} ${fmt(length)}`, hex);
    const p = [0, 0, 0];
    p[a] = length * 1.06;
    end.position.set(...p);
    group.add(end);
    if (a === 2) return;   // the z axis runs through the object: its end label only
    const mid = textSprite(fmt(length / 2), hex, 0.015);
    p[a] = length / 2;
    p[a === 0 ? 1 : 0] -= 4 * t;
    mid.position.set(...p);
    group.add(mid);
  });
  return group;
}
