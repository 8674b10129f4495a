// featurelines viewer: the page script of `featurelines view` (inlined into view.html with
// three.js). Reads the embedded data block (base64 binary arrays), builds the mesh, the lines
// (LineSegments2: pixel-wide lines, which WebGL's native lines cannot do) and the points, and
// wires the controls. Colours are the PNG renderer's palette (render/render.h), given in sRGB.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { LineSegments2 } from 'three/examples/jsm/lines/LineSegments2.js';
import { LineSegmentsGeometry } from 'three/examples/jsm/lines/LineSegmentsGeometry.js';
import { LineMaterial } from 'three/examples/jsm/lines/LineMaterial.js';

const t0 = performance.now();
performance.mark('fl-start');
const data = JSON.parse(document.getElementById('fl-data').textContent);

function decode(name, Type) {
  const s = data.buffers[name];
  if (s === undefined) return null;
  let bytes;
  if (typeof Uint8Array.fromBase64 === 'function') {
    bytes = Uint8Array.fromBase64(s);
  } else {
    const bin = atob(s);
    bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  }
  if (bytes.byteOffset % Type.BYTES_PER_ELEMENT) bytes = bytes.slice();
  return new Type(bytes.buffer, bytes.byteOffset, bytes.byteLength / Type.BYTES_PER_ELEMENT);
}

const positions = decode('positions', Float32Array);
const indices = decode('indices', Uint32Array);
const k1 = decode('k1', Float32Array);
const k2 = decode('k2', Float32Array);
const feature = decode('feature', Uint8Array);
const convexity = decode('convexity', Int8Array);
const saliency = decode('saliency', Uint8Array);
const faceRgb = decode('face_rgb', Uint8Array);  // 3 per face (regions), sRGB
const linePoints = decode('line_points', Float32Array);
const lineOffsets = decode('line_offsets', Uint32Array);
const lineKind = decode('line_kind', Uint8Array);
const lineC0 = decode('line_c0', Uint8Array);
const lineClosed = decode('line_closed', Uint8Array);
const nV = positions.length / 3;
performance.mark('fl-decoded');
const centre = data.centre;

const SRGB = {
  convex: [220, 20, 30], concave: [20, 80, 230], inflection: [0, 170, 60],
  c0: [220, 20, 30], c1: [245, 200, 0], surface: [209, 209, 209],
};
const KIND_NAMES = ['convex', 'concave', 'inflection'];
const FIELD_STOPS = [[0.13, 0.40, 0.67], [0.57, 0.77, 0.87], [0.97, 0.97, 0.97], [0.96, 0.65, 0.51], [0.70, 0.09, 0.17]];
const linear = (rgb255) => new THREE.Color().setRGB(rgb255[0] / 255, rgb255[1] / 255, rgb255[2] / 255, THREE.SRGBColorSpace);

document.getElementById('title').textContent = data.title;
for (let k = 0; k < 3; ++k) document.getElementById('sw-' + k).style.background = `rgb(${SRGB[KIND_NAMES[k]].join(',')})`;

// --- renderer, camera, lights -------------------------------------------------------------
const container = document.getElementById('view');
// MSAA costs a software rasteriser (no GPU) seconds per frame on a million faces: big meshes
// go without it. preserveDrawingBuffer keeps the last frame readable (tests, screenshots).
const renderer = new THREE.WebGLRenderer({ antialias: indices.length < 3 * 300000, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setSize(window.innerWidth, window.innerHeight);
renderer.setClearColor(0xffffff, 1);
container.appendChild(renderer.domElement);

const scene = new THREE.Scene();
const up = data.up === 'x' ? new THREE.Vector3(1, 0, 0) : data.up === 'y' ? new THREE.Vector3(0, 1, 0) : new THREE.Vector3(0, 0, 1);
const front = data.up === 'z' ? new THREE.Vector3(0, -1, 0) : new THREE.Vector3(0, 0, 1);
const side = new THREE.Vector3().crossVectors(up, front).normalize();

const geometry = new THREE.BufferGeometry();
geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
geometry.setIndex(new THREE.BufferAttribute(indices, 1));
const colors = new Float32Array(3 * nV);
geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
geometry.computeBoundingSphere();
const radius = Math.max(geometry.boundingSphere.radius, 1e-9);

const camera = new THREE.PerspectiveCamera(35, window.innerWidth / window.innerHeight, radius / 100, radius * 100);
camera.up.copy(up);
function homeView() {
  const az = 35 * Math.PI / 180, el = 25 * Math.PI / 180;
  const dir = front.clone().multiplyScalar(Math.cos(az)).addScaledVector(side, Math.sin(az))
    .multiplyScalar(Math.cos(el)).addScaledVector(up, Math.sin(el)).normalize();
  const vfov = camera.fov * Math.PI / 180;
  const hfov = 2 * Math.atan(Math.tan(vfov / 2) * camera.aspect);
  const dist = 0.95 * radius / Math.sin(Math.min(vfov, hfov) / 2);
  camera.position.copy(geometry.boundingSphere.center).addScaledVector(dir, dist);
  camera.lookAt(geometry.boundingSphere.center);
}
homeView();
scene.add(camera);
scene.add(new THREE.AmbientLight(0xffffff, 1.0));
const headlight = new THREE.DirectionalLight(0xffffff, 2.2);
headlight.position.set(0, 0, 1);  // in camera space: light from the eye
camera.add(headlight);
camera.add(headlight.target);

const material = new THREE.MeshPhongMaterial({
  vertexColors: true, flatShading: true, side: THREE.DoubleSide, shininess: 12,
  specular: new THREE.Color(0x111111), polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
});
const mesh = new THREE.Mesh(geometry, material);
scene.add(mesh);

// --- curvature field -----------------------------------------------------------------------
const LUT = new Float32Array(3 * 256);
for (let i = 0; i < 256; ++i) {
  const u = i / 255 * 4, j = Math.min(3, Math.floor(u)), f = u - j;
  const c = new THREE.Color().setRGB(
    FIELD_STOPS[j][0] * (1 - f) + FIELD_STOPS[j + 1][0] * f,
    FIELD_STOPS[j][1] * (1 - f) + FIELD_STOPS[j + 1][1] * f,
    FIELD_STOPS[j][2] * (1 - f) + FIELD_STOPS[j + 1][2] * f, THREE.SRGBColorSpace);
  LUT.set([c.r, c.g, c.b], 3 * i);
}
function fieldValue(name, v) {
  const a = k1[v], b = k2 ? k2[v] : 0;
  return name === 'k1' ? a : name === 'mean' ? 0.5 * (a + b) : a * b;
}
function robustRange(values) {
  const mag = Float32Array.from(values, Math.abs).filter(Number.isFinite).sort();
  if (mag.length === 0) return 1;
  const r = mag[Math.min(mag.length - 1, Math.floor(0.98 * mag.length))];
  return r > 0 ? r : (mag[mag.length - 1] > 0 ? mag[mag.length - 1] : 1);
}
const fmt = (x) => Number(x.toPrecision(3)).toString();
// Region colours are per face: shared vertices cannot carry them, so the mesh switches to a
// non-indexed copy (three corners per face, built on first use).
let regionGeometry = null;
function regionsGeometry() {
  if (regionGeometry) return regionGeometry;
  const nF = indices.length / 3;
  const pos = new Float32Array(9 * nF), col = new Float32Array(9 * nF);
  const cache = new Map(), c = new THREE.Color();
  for (let f = 0; f < nF; ++f) {
    const key = (faceRgb[3 * f] << 16) | (faceRgb[3 * f + 1] << 8) | faceRgb[3 * f + 2];
    let lin = cache.get(key);
    if (!lin) {
      c.setRGB(faceRgb[3 * f] / 255, faceRgb[3 * f + 1] / 255, faceRgb[3 * f + 2] / 255, THREE.SRGBColorSpace);
      lin = [c.r, c.g, c.b];
      cache.set(key, lin);
    }
    for (let k = 0; k < 3; ++k) {
      const v = indices[3 * f + k], o = 9 * f + 3 * k;
      pos[o] = positions[3 * v]; pos[o + 1] = positions[3 * v + 1]; pos[o + 2] = positions[3 * v + 2];
      col[o] = lin[0]; col[o + 1] = lin[1]; col[o + 2] = lin[2];
    }
  }
  regionGeometry = new THREE.BufferGeometry();
  regionGeometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  regionGeometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
  regionGeometry.computeBoundingSphere();
  return regionGeometry;
}
function setField(name) {
  const legend = document.getElementById('legend');
  if (name === 'regions' && faceRgb) {
    mesh.geometry = regionsGeometry();
    legend.style.display = 'none';
    render();
    return;
  }
  mesh.geometry = geometry;
  if (name === 'none' || !k1 || (name !== 'k1' && !k2)) {
    const g = linear(SRGB.surface);
    for (let v = 0; v < nV; ++v) { colors[3 * v] = g.r; colors[3 * v + 1] = g.g; colors[3 * v + 2] = g.b; }
    legend.style.display = 'none';
  } else {
    const values = new Float32Array(nV);
    for (let v = 0; v < nV; ++v) values[v] = fieldValue(name, v);
    const range = robustRange(values);
    for (let v = 0; v < nV; ++v) {
      const t = Number.isFinite(values[v]) ? Math.max(-1, Math.min(1, values[v] / range)) : 0;
      const i = Math.round((t + 1) * 127.5);
      colors[3 * v] = LUT[3 * i]; colors[3 * v + 1] = LUT[3 * i + 1]; colors[3 * v + 2] = LUT[3 * i + 2];
    }
    document.getElementById('lg-max').textContent = fmt(range);
    document.getElementById('lg-min').textContent = fmt(-range);
    legend.style.display = 'block';
  }
  geometry.attributes.color.needsUpdate = true;
  render();
}

// --- lines: one object per (kind, continuity) so that both toggles are plain visibility ------
const lineMaterial = new LineMaterial({ linewidth: 3.5, vertexColors: true, worldUnits: false });
lineMaterial.resolution.set(window.innerWidth, window.innerHeight);
// Lines are drawn nearer the eye than the surface they lie on by render::surface_lift() (the
// page's line_lift: three times the surface's roughness, 0.1-1 mean edge length), at most 2 % of
// the model's size, as in `featurelines render`: on a noisy scan the bumps otherwise rise over a
// line lying on the surface wherever it is seen obliquely, and a whole line shows as dashes.
const lineLift = Math.min(Number.isFinite(data.line_lift) ? data.line_lift : 0, 0.04 * radius);
lineMaterial.onBeforeCompile = (shader) => {
  shader.uniforms.lineLift = { value: lineLift };
  shader.vertexShader = 'uniform float lineLift;\n' + shader.vertexShader.replace(
    'vec4 end = modelViewMatrix * vec4( instanceEnd, 1.0 );',
    'vec4 end = modelViewMatrix * vec4( instanceEnd, 1.0 );\n' +
    '\t\t\tstart.xyz -= normalize( start.xyz ) * lineLift;\n' +
    '\t\t\tend.xyz -= normalize( end.xyz ) * lineLift;');
};
const lineGroups = [];  // {kind, c0, object, geometry, nSegments}
function lineColor(kind, c0, scheme) {
  return linear(scheme === 'c0c1' ? (c0 ? SRGB.c0 : SRGB.c1) : SRGB[KIND_NAMES[kind]]);
}
function buildLines() {
  const nLines = lineKind.length;
  const buckets = new Map();
  for (let l = 0; l < nLines; ++l) {
    const key = lineKind[l] * 2 + lineC0[l];
    if (!buckets.has(key)) buckets.set(key, []);
    const seg = buckets.get(key);
    const a = lineOffsets[l], b = lineOffsets[l + 1], m = b - a;
    const n = lineClosed[l] && m > 2 ? m : m - 1;
    for (let i = 0; i < n; ++i) {
      const p = a + i, q = a + (i + 1) % m;
      seg.push(linePoints[3 * p], linePoints[3 * p + 1], linePoints[3 * p + 2],
        linePoints[3 * q], linePoints[3 * q + 1], linePoints[3 * q + 2]);
    }
  }
  for (const [key, seg] of buckets) {
    if (seg.length === 0) continue;
    const g = new LineSegmentsGeometry();
    g.setPositions(seg);
    const obj = new LineSegments2(g, lineMaterial);
    obj.renderOrder = 1;
    scene.add(obj);
    lineGroups.push({ kind: key >> 1, c0: key & 1, object: obj, geometry: g, nSegments: seg.length / 6 });
  }
}
function colorLines(scheme) {
  for (const grp of lineGroups) {
    const c = lineColor(grp.kind, grp.c0, scheme);
    const arr = new Float32Array(6 * grp.nSegments);
    for (let i = 0; i < 2 * grp.nSegments; ++i) arr.set([c.r, c.g, c.b], 3 * i);
    grp.geometry.setColors(arr);
  }
  render();
}
function updateVisibility() {
  const kindOn = KIND_NAMES.map((k) => document.getElementById('show-' + k).checked);
  const c0On = document.getElementById('show-c0').checked, c1On = document.getElementById('show-c1').checked;
  for (const grp of lineGroups) grp.object.visible = kindOn[grp.kind] && (grp.c0 ? c0On : c1On);
  if (points) points.visible = document.getElementById('show-points').checked;
  mesh.visible = document.getElementById('show-mesh').checked;
  render();
}

// --- characteristic points -----------------------------------------------------------------
let points = null;
if (feature) {
  const pp = [], pc = [];
  const red = linear(SRGB.convex), blue = linear(SRGB.concave), grey = linear([110, 110, 110]);
  for (let v = 0; v < nV; ++v) {
    if (!feature[v]) continue;
    pp.push(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
    const c = convexity && convexity[v] > 0 ? red : convexity && convexity[v] < 0 ? blue : grey;
    pc.push(c.r, c.g, c.b);
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pp, 3));
  g.setAttribute('color', new THREE.Float32BufferAttribute(pc, 3));
  const dot = document.createElement('canvas');
  dot.width = dot.height = 32;
  const ctx = dot.getContext('2d');
  ctx.beginPath(); ctx.arc(16, 16, 14, 0, 2 * Math.PI); ctx.fillStyle = '#fff'; ctx.fill();
  ctx.lineWidth = 3; ctx.strokeStyle = '#222'; ctx.stroke();
  points = new THREE.Points(g, new THREE.PointsMaterial({
    size: 6, sizeAttenuation: false, vertexColors: true, map: new THREE.CanvasTexture(dot), alphaTest: 0.5,
  }));
  points.renderOrder = 2;
  points.visible = false;
  scene.add(points);
} else {
  document.getElementById('show-points').disabled = true;
}
{
  const select = document.getElementById('field');
  for (const option of select.options) {
    if (option.value === 'regions') option.disabled = !faceRgb;
    else if (option.value !== 'none') option.disabled = !k1 || (option.value !== 'k1' && !k2);
  }
  if (!k1 && !faceRgb) select.disabled = true;
}

// --- picking ---------------------------------------------------------------------------------
const raycaster = new THREE.Raycaster();
const marker = new THREE.Mesh(new THREE.SphereGeometry(radius * 0.012, 16, 8),
  new THREE.MeshBasicMaterial({ color: 0x111111 }));
marker.visible = false;
scene.add(marker);
const SALIENCY = ['surface', 'crease', 'corner'];
function describe(v) {
  const x = positions[3 * v] + centre[0], y = positions[3 * v + 1] + centre[1], z = positions[3 * v + 2] + centre[2];
  const lines = [`vertex    ${v}`, `position  ${fmt(x)} ${fmt(y)} ${fmt(z)}`];
  if (k1) lines.push(`k1        ${fmt(k1[v])}`);
  if (k2) lines.push(`k2        ${fmt(k2[v])}`);
  if (k1 && k2) lines.push(`mean      ${fmt(0.5 * (k1[v] + k2[v]))}`, `gaussian  ${fmt(k1[v] * k2[v])}`);
  if (saliency) lines.push(`saliency  ${SALIENCY[saliency[v]] ?? saliency[v]} (${saliency[v]})`);
  if (feature) {
    const names = ['C0', 'C1', 'C2', 'C3'].filter((_, b) => feature[v] & (1 << b));
    lines.push(`feature   ${names.length ? names.join(' ') : 'none'} (${feature[v]})`);
  }
  if (convexity) lines.push(`convexity ${convexity[v] > 0 ? '+1 convex' : convexity[v] < 0 ? '-1 concave' : '0'}`);
  return lines.join('\n');
}
function pickAt(clientX, clientY) {
  const rect = renderer.domElement.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  const hit = raycaster.intersectObject(mesh, false)[0];
  if (!hit) return -1;
  // On the region copy the hit's corners are corner numbers: map them back to vertices.
  const vertexOf = mesh.geometry === geometry ? (i) => i : (i) => indices[i];
  let best = -1, bestD = Infinity;
  for (const v of [vertexOf(hit.face.a), vertexOf(hit.face.b), vertexOf(hit.face.c)]) {
    const d = hit.point.distanceToSquared(new THREE.Vector3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]));
    if (d < bestD) { bestD = d; best = v; }
  }
  marker.position.set(positions[3 * best], positions[3 * best + 1], positions[3 * best + 2]);
  marker.visible = true;
  document.getElementById('info').textContent = describe(best);
  render();
  return best;
}
let down = null;
renderer.domElement.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
renderer.domElement.addEventListener('pointerup', (e) => {
  if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 4) pickAt(e.clientX, e.clientY);
  down = null;
});

// --- wiring ------------------------------------------------------------------------------------
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.copy(geometry.boundingSphere.center);
controls.screenSpacePanning = true;
controls.update();
let pending = false;
function render() {
  if (pending) return;
  pending = true;
  requestAnimationFrame(() => { pending = false; renderer.render(scene, camera); });
}
controls.addEventListener('change', render);
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  lineMaterial.resolution.set(window.innerWidth, window.innerHeight);
  render();
});
for (const id of ['show-convex', 'show-concave', 'show-inflection', 'show-c0', 'show-c1', 'show-points', 'show-mesh'])
  document.getElementById(id).addEventListener('change', updateVisibility);
document.getElementById('field').addEventListener('change', (e) => setField(e.target.value));
document.getElementById('line-colors').addEventListener('change', (e) => colorLines(e.target.value));
window.addEventListener('keydown', (e) => { if (e.key === 'h') { homeView(); controls.update(); render(); } });

buildLines();
colorLines('kind');
setField(faceRgb ? 'regions' : 'none');
if (faceRgb) document.getElementById('field').value = 'regions';
updateVisibility();
performance.mark('fl-built');
renderer.render(scene, camera);
performance.mark('fl-rendered');
const loadMs = performance.now() - t0;
document.getElementById('stats').textContent =
  `${nV.toLocaleString()} vertices, ${(indices.length / 3).toLocaleString()} faces, ${data.n_lines} lines; opened in ${loadMs.toFixed(0)} ms. Drag: orbit, wheel: zoom, right-drag: pan, h: home view, click: inspect.`;

// Test hooks (tests/viewer/viewer.test.mjs): frame readiness and screen positions.
window.flViewer = {
  ready: true,
  loadMs,
  nVertices: nV,
  nFaces: indices.length / 3,
  hasRegions: !!faceRgb,
  setSurface: (name) => { document.getElementById('field').value = name; setField(name); },
  lineGroups: lineGroups.map((g) => ({ kind: KIND_NAMES[g.kind], c0: !!g.c0, segments: g.nSegments })),
  // Screen (CSS pixel) position of a model point given in the input's coordinates.
  screenOf(x, y, z) {
    const p = new THREE.Vector3(x - centre[0], y - centre[1], z - centre[2]).project(camera);
    const rect = renderer.domElement.getBoundingClientRect();
    return [rect.left + (p.x + 1) / 2 * rect.width, rect.top + (1 - p.y) / 2 * rect.height];
  },
  frameDone: () => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))),
};
