// Browser test of `featurelines view`: writes a small vertices.ply + lines.json, runs the CLI,
// opens the HTML from file:// in headless chromium (SwiftShader WebGL, no GPU) with
// playwright-core, and checks pixels and interactions.
//
// node tests/viewer/viewer.test.mjs --cli build/featurelines --node-modules viewer/node_modules
//      [--workdir DIR] [--chromium /usr/bin/chromium] [--bench-faces 1000000]
// Exit 0 all passed, 1 a failure, 77 skipped (no chromium or no node_modules: viewer/setup.sh).
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { pathToFileURL } from 'node:url';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const cli = args.cli;
const nodeModules = path.resolve(args['node-modules'] ?? path.join(import.meta.dirname ?? '.', '../../viewer/node_modules'));
const chromiumPath = args.chromium ?? process.env.FL_CHROMIUM ?? '/usr/bin/chromium';
const workdir = path.resolve(args.workdir ?? fs.mkdtempSync(path.join(os.tmpdir(), 'fl-viewer-')));

function skip(why) {
  console.log(`SKIP: viewer_browser: ${why}`);
  process.exit(77);
}
if (!cli || !fs.existsSync(cli)) {
  console.error(`viewer.test: --cli ${cli}: no such executable`);
  process.exit(1);
}
if (!fs.existsSync(chromiumPath)) skip(`${chromiumPath} not found (apt-get install chromium)`);
if (!fs.existsSync(path.join(nodeModules, 'playwright-core')) || !fs.existsSync(path.join(nodeModules, 'three')))
  skip(`${nodeModules} lacks three / playwright-core (run viewer/setup.sh)`);
const { chromium } = createRequire(path.join(nodeModules, 'x.js'))('playwright-core');
fs.mkdirSync(workdir, { recursive: true });

// --- test input: a cube whose 12 edges are lines of three kinds ------------------------------
// Top edges convex (red), vertical edges concave (blue), bottom edges inflection (green), so an
// iso view (z up) shows all three. Per-vertex k1 = x + 2, k2 = y - z: a field with both signs.
function writeInput(stem, n) {
  const P = [], F = [];
  const faces = [ // origin, u, v of each unit face of [-1,1]^3, outward
    [[-1, -1, 1], [1, 0, 0], [0, 1, 0]], [[-1, 1, -1], [1, 0, 0], [0, -1, 0]],
    [[1, -1, -1], [0, 1, 0], [0, 0, 1]], [[-1, 1, -1], [0, -1, 0], [0, 0, 1]],
    [[-1, 1, -1], [0, 0, 1], [1, 0, 0]].map((x, i) => (i === 0 ? [1, 1, -1] : x)), [[-1, -1, -1], [1, 0, 0], [0, 0, 1]],
  ];
  faces[4] = [[1, 1, -1], [-1, 0, 0], [0, 0, 1]];
  for (const [o, u, v] of faces) {
    const base = P.length;
    for (let j = 0; j <= n; ++j)
      for (let i = 0; i <= n; ++i)
        P.push([0, 1, 2].map((k) => o[k] + 2 * (u[k] * i + v[k] * j) / n));
    for (let j = 0; j < n; ++j)
      for (let i = 0; i < n; ++i) {
        const a = base + j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
        F.push([a, b, c], [a, c, d]);
      }
  }
  const onEdge = (p) => p.filter((x) => Math.abs(Math.abs(x) - 1) < 1e-9).length;
  const rows = P.map(([x, y, z]) => {
    const e = onEdge([x, y, z]);
    const conv = e >= 2 ? (Math.abs(z - 1) < 1e-9 ? 1 : -1) : 0;
    return `${x} ${y} ${z} 0 0 1 ${x + 2} ${y - z} 1 0 0 0 1 0 ${e >= 3 ? 2 : e === 2 ? 1 : 0} ${e >= 2 ? 1 : 0} ${conv} 200 200 200`;
  });
  const header = ['ply', 'format ascii 1.0', `element vertex ${P.length}`,
    ...'x y z nx ny nz k1 k2 e2x e2y e2z e3x e3y e3z'.split(' ').map((p) => `property float ${p}`),
    'property uchar saliency', 'property uchar feature', 'property char convexity',
    'property uchar red', 'property uchar green', 'property uchar blue',
    `element face ${F.length}`, 'property list uchar int vertex_indices', 'end_header'];
  fs.writeFileSync(path.join(workdir, `${stem}.vertices.ply`),
    [...header, ...rows, ...F.map((f) => `3 ${f.join(' ')}`)].join('\n') + '\n');
  const corners = [[-1, -1], [1, -1], [1, 1], [-1, 1]];
  const lines = [];
  let id = 0;
  const seg = (a, b, m = 8) => Array.from({ length: m + 1 }, (_, i) => a.map((x, k) => x + (b[k] - x) * i / m));
  for (let i = 0; i < 4; ++i) {
    const [x0, y0] = corners[i], [x1, y1] = corners[(i + 1) % 4];
    lines.push({ id: id++, continuity: 'C0', kind: 'convex', closed: false, points: seg([x0, y0, 1], [x1, y1, 1]) });
    lines.push({ id: id++, continuity: 'C1', kind: 'inflection', closed: false, points: seg([x0, y0, -1], [x1, y1, -1]) });
    lines.push({ id: id++, continuity: 'C0', kind: 'concave', closed: false, points: seg([x0, y0, -1], [x0, y0, 1]) });
  }
  fs.writeFileSync(path.join(workdir, `${stem}.lines.json`), JSON.stringify({ format: 'featurelines.lines/1', lines }));
}

// A 40 × 40 grid of unit cells with bumps of 0.3 (a quarter of an edge: a noisy scan), and one
// convex line along its middle row of vertices.
function writeBumpy(stem) {
  const n = 40, P = [], F = [];
  const z = (x, y) => 0.3 * Math.sin(2.1 * x + 0.7) * Math.sin(1.9 * y + 0.2);
  for (let j = 0; j <= n; ++j) for (let i = 0; i <= n; ++i) P.push([i - n / 2, j - n / 2, z(i, j)]);
  for (let j = 0; j < n; ++j)
    for (let i = 0; i < n; ++i) {
      const a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      F.push([a, b, c], [a, c, d]);
    }
  const header = ['ply', 'format ascii 1.0', `element vertex ${P.length}`, 'property float x', 'property float y',
    'property float z', `element face ${F.length}`, 'property list uchar int vertex_indices', 'end_header'];
  fs.writeFileSync(path.join(workdir, `${stem}.vertices.ply`),
    [...header, ...P.map((p) => p.join(' ')), ...F.map((f) => `3 ${f.join(' ')}`)].join('\n') + '\n');
  const points = Array.from({ length: 31 }, (_, k) => [5 + k - n / 2, 0, z(5 + k, n / 2)]);
  fs.writeFileSync(path.join(workdir, `${stem}.lines.json`), JSON.stringify({ format: 'featurelines.lines/1',
    lines: [{ id: 0, continuity: 'C0', kind: 'convex', closed: false, points }] }));
}

// A large binary PLY (torus grid) for the load-time measurement.
function writeBig(stem, nFaces) {
  const nu = Math.round(Math.sqrt(nFaces)), nv = Math.round(nFaces / 2 / nu);
  const nVert = nu * nv, nF = 2 * nu * nv;
  const header = `ply\nformat binary_little_endian 1.0\nelement vertex ${nVert}\nproperty float x\nproperty float y\nproperty float z\nproperty float k1\nproperty float k2\nelement face ${nF}\nproperty list uchar int vertex_indices\nend_header\n`;
  const vb = Buffer.alloc(nVert * 20), fb = Buffer.alloc(nF * 13);
  for (let i = 0; i < nu; ++i)
    for (let j = 0; j < nv; ++j) {
      const u = 2 * Math.PI * i / nu, v = 2 * Math.PI * j / nv, o = 20 * (i * nv + j);
      vb.writeFloatLE((2 + Math.cos(v)) * Math.cos(u), o); vb.writeFloatLE((2 + Math.cos(v)) * Math.sin(u), o + 4);
      vb.writeFloatLE(Math.sin(v), o + 8); vb.writeFloatLE(1, o + 12); vb.writeFloatLE(Math.cos(v) / (2 + Math.cos(v)), o + 16);
    }
  let o = 0;
  for (let i = 0; i < nu; ++i)
    for (let j = 0; j < nv; ++j) {
      const a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv, d = i * nv + (j + 1) % nv;
      for (const t of [[a, b, c], [a, c, d]]) { fb.writeUInt8(3, o); fb.writeInt32LE(t[0], o + 1); fb.writeInt32LE(t[1], o + 5); fb.writeInt32LE(t[2], o + 9); o += 13; }
    }
  fs.writeFileSync(path.join(workdir, `${stem}.vertices.ply`), Buffer.concat([Buffer.from(header), vb, fb]));
  return nF;
}

function runCli(cliArgs) {
  const r = spawnSync(cli, cliArgs, { encoding: 'utf8' });
  return { code: r.status, stderr: r.stderr ?? '' };
}

// --- the browser ------------------------------------------------------------------------------
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'fl-chromium-'));
let context;
async function openPage(html, width = 900, height = 650) {
  const page = await context.newPage();
  await page.setViewportSize({ width, height });
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  const t = Date.now();
  await page.goto(pathToFileURL(html).href);
  await page.waitForFunction(() => window.flViewer && window.flViewer.ready, null, { timeout: 120000 });
  const wallMs = Date.now() - t;
  await page.evaluate(() => window.flViewer.frameDone());
  return { page, errors, wallMs };
}

// Counts WebGL canvas pixels near an sRGB colour (the drawing buffer itself, not the panels
// over it; the page keeps it with preserveDrawingBuffer).
async function countColours(page, colours, tol = 40) {
  return page.evaluate(async ({ colours, tol }) => {
    const src = document.querySelector('#view canvas');
    const img = new Image();
    img.src = src.toDataURL('image/png');
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const out = {};
    for (const [name, rgb] of Object.entries(colours)) {
      let n = 0;
      for (let i = 0; i < d.length; i += 4)
        if (Math.abs(d[i] - rgb[0]) <= tol && Math.abs(d[i + 1] - rgb[1]) <= tol && Math.abs(d[i + 2] - rgb[2]) <= tol) ++n;
      out[name] = n;
    }
    return out;
  }, { colours, tol });
}

const COLOURS = { red: [220, 20, 30], blue: [20, 80, 230], green: [0, 170, 60] };
const results = [];
async function test(name, fn) {
  try {
    await fn();
    results.push([name, true]);
    console.log(`ok   ${name}`);
  } catch (e) {
    results.push([name, false]);
    console.log(`FAIL ${name}: ${e.stack ?? e}`);
  }
}
function assert(cond, msg) { if (!cond) throw new Error(msg); }

let page, errors;
try {
  context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--disable-quic',
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });

  writeInput('cube', 8);
  const html = path.join(workdir, 'cube.html');

  await test('view writes one self-contained HTML file', async () => {
    fs.rmSync(html, { force: true });
    const r = runCli(['view', path.join(workdir, 'cube.vertices.ply'), '--lines', path.join(workdir, 'cube.lines.json'),
      '--three', path.join(nodeModules, 'three'), '-o', html]);
    assert(r.code === 0, `exit ${r.code}: ${r.stderr}`);
    const text = fs.readFileSync(html, 'utf8');
    assert(!/(src|href)\s*=\s*["'](https?:|\/\/)/.test(text), 'the page references an external resource');
    const bad = runCli(['view', path.join(workdir, 'cube.vertices.ply'), '--three', path.join(workdir, 'nope'), '-o', path.join(workdir, 'x.html')]);
    assert(bad.code === 1 && bad.stderr.trim().split('\n').length === 1 && bad.stderr.includes('three.js'),
      `missing three.js: exit ${bad.code}, stderr ${bad.stderr}`);
  });

  await test('page loads with no console error and draws the three line colours', async () => {
    ({ page, errors } = await openPage(html));
    const n = await countColours(page, COLOURS);
    assert(errors.length === 0, `console errors: ${errors.join(' | ')}`);
    for (const k of Object.keys(COLOURS)) assert(n[k] > 150, `${k} pixels: ${n[k]} (${JSON.stringify(n)})`);
  });

  await test('a kind toggle hides exactly its colour', async () => {
    await page.uncheck('#show-convex');
    await page.evaluate(() => window.flViewer.frameDone());
    const n = await countColours(page, COLOURS);
    assert(n.red < 10, `red pixels left with convex hidden: ${n.red}`);
    assert(n.blue > 150 && n.green > 150, `others vanished too: ${JSON.stringify(n)}`);
    await page.check('#show-convex');
    await page.evaluate(() => window.flViewer.frameDone());
    const m = await countColours(page, COLOURS);
    assert(m.red > 150, `red back: ${m.red}`);
  });

  await test('a click on the mesh reports the vertex (k1, k2, saliency, feature)', async () => {
    // A point on the front face (y = -1), off the lines and clear of the panels.
    const [x, y] = await page.evaluate(() => window.flViewer.screenOf(0.25, -1, -0.3));
    await page.mouse.click(x, y);
    await page.evaluate(() => window.flViewer.frameDone());
    const info = await page.textContent('#info');
    for (const key of ['vertex', 'k1', 'k2', 'saliency', 'feature'])
      assert(info.includes(key), `info panel lacks ${key}: ${info}`);
    const k1 = Number(/k1\s+(-?[\d.e+-]+)/.exec(info)[1]);
    assert(Math.abs(k1 - 2.25) < 0.3, `k1 = x + 2 near x = 0.25: got ${k1}`);
    assert(/saliency\s+surface/.test(info), `interior vertex: ${info}`);
  });

  await test('the field switch colours the surface blue to red', async () => {
    await page.uncheck('#show-convex'); await page.uncheck('#show-concave'); await page.uncheck('#show-inflection');
    await page.selectOption('#field', 'k1');
    await page.evaluate(() => window.flViewer.frameDone());
    const warm = await countColours(page, { red: [180, 30, 45], blue: [40, 105, 170] }, 60);
    await page.selectOption('#field', 'none');
    await page.evaluate(() => window.flViewer.frameDone());
    const grey = await countColours(page, { red: [180, 30, 45], blue: [40, 105, 170] }, 60);
    assert(warm.red + warm.blue > 2000, `field colours: ${JSON.stringify(warm)}`);
    assert(grey.red + grey.blue < 50, `no field but colours: ${JSON.stringify(grey)}`);
    assert(errors.length === 0, `console errors: ${errors.join(' | ')}`);
  });
  await page.close();

  await test('a line on a bumpy surface is drawn whole, not as dashes', async () => {
    writeBumpy('bumpy');
    const bhtml = path.join(workdir, 'bumpy.html');
    const r = runCli(['view', path.join(workdir, 'bumpy.vertices.ply'), '--lines', path.join(workdir, 'bumpy.lines.json'),
      '--three', path.join(nodeModules, 'three'), '-o', bhtml]);
    assert(r.code === 0, `exit ${r.code}: ${r.stderr}`);
    const o = await openPage(bhtml);
    const shown = (await countColours(o.page, { red: COLOURS.red })).red;
    await o.page.uncheck('#show-mesh');
    await o.page.evaluate(() => window.flViewer.frameDone());
    const whole = (await countColours(o.page, { red: COLOURS.red })).red;
    // Without the lift the bumps in front of the line hid 22 % of it (653 of 840 pixels shown).
    assert(whole > 300 && shown >= 0.95 * whole, `line pixels with the mesh ${shown}, without ${whole}`);
    await o.page.close();
  });

  await test('view --regions colours the surface by region, a colour per face', async () => {
    // Six regions, one per cube face (the writeInput faces come in blocks of 2·8² triangles).
    const nF = 6 * 2 * 8 * 8;
    const faceRegion = Array.from({ length: nF }, (_, f) => Math.floor(f / 128));
    const regions = Array.from({ length: 6 }, (_, id) => ({ id, type: 'plane', params: { normal: [0, 0, 1], point: [0, 0, 0] }, rms: 0, area: 4, faces: 128,
      neighbours: [], fillet: id === 5 ? { radius: 0.1, between: [0, 1] } : null, chamfer: null }));
    fs.writeFileSync(path.join(workdir, 'cube.regions.json'), JSON.stringify({ format: 'featurelines.regions/1', regions, face_region: faceRegion }));
    const rhtml = path.join(workdir, 'regions.html');
    const r = runCli(['view', path.join(workdir, 'cube.vertices.ply'), '--regions', path.join(workdir, 'cube.regions.json'),
      '--three', path.join(nodeModules, 'three'), '-o', rhtml]);
    assert(r.code === 0, `exit ${r.code}: ${r.stderr}`);
    const o = await openPage(rhtml);
    assert(await o.page.evaluate(() => window.flViewer.hasRegions), 'no regions in the page');
    for (const id of ['#show-convex', '#show-concave', '#show-inflection']) await o.page.uncheck(id);
    await o.page.evaluate(() => window.flViewer.frameDone());
    // Saturated surface pixels: many with region colours (the page opens on them), none on grey.
    const saturated = () => o.page.evaluate(async () => {
      const src = document.querySelector('#view canvas');
      const img = new Image(); img.src = src.toDataURL('image/png'); await img.decode();
      const c = document.createElement('canvas'); c.width = img.width; c.height = img.height;
      const g = c.getContext('2d'); g.drawImage(img, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) n += Math.max(d[i], d[i + 1], d[i + 2]) - Math.min(d[i], d[i + 1], d[i + 2]) > 60;
      return n;
    });
    const coloured = await saturated();
    await o.page.evaluate(() => window.flViewer.setSurface('none'));
    await o.page.evaluate(() => window.flViewer.frameDone());
    const grey = await saturated();
    assert(coloured > 5000, `region colours: ${coloured} saturated pixels`);
    assert(grey < 50, `grey surface but ${grey} saturated pixels`);
    assert(o.errors.length === 0, o.errors.join(' | '));
    await o.page.close();
    // A regions file of another mesh: one line, exit 1.
    writeInput('small', 4);
    const bad = runCli(['view', path.join(workdir, 'small.vertices.ply'), '--regions', path.join(workdir, 'cube.regions.json'),
      '--three', path.join(nodeModules, 'three'), '-o', path.join(workdir, 'bad.html')]);
    assert(bad.code === 1 && bad.stderr.trim().split('\n').length === 1 && bad.stderr.includes('face regions'),
      `mismatched regions: exit ${bad.code}, stderr ${bad.stderr}`);
  });

  if (args['bench-faces']) {
    await test(`load time of a ${args['bench-faces']}-face mesh`, async () => {
      const nF = writeBig('big', Number(args['bench-faces']));
      const big = path.join(workdir, 'big.html');
      const t = Date.now();
      const r = runCli(['view', path.join(workdir, 'big.vertices.ply'), '--three', path.join(nodeModules, 'three'), '-o', big]);
      assert(r.code === 0, r.stderr);
      const cliMs = Date.now() - t;
      const o = await openPage(big);
      const inPage = await o.page.evaluate(() => window.flViewer.loadMs);
      console.log(`     ${nF} faces: html ${(fs.statSync(big).size / 1e6).toFixed(1)} MB, featurelines view ${cliMs} ms, ` +
        `page open to first frame ${o.wallMs} ms (script ${inPage.toFixed(0)} ms)`);
      const t1 = Date.now();
      await o.page.mouse.click(450, 325);
      await o.page.evaluate(() => window.flViewer.frameDone());
      console.log(`     click-to-inspect ${Date.now() - t1} ms: ${(await o.page.textContent('#info')).split('\n')[0]}`);
      assert(o.errors.length === 0, o.errors.join(' | '));
      await o.page.close();
    });
  }
} catch (e) {
  results.push(['browser session', false]);
  console.log(`FAIL browser session: ${e.stack ?? e}`);
} finally {
  if (context) await context.close();
  fs.rmSync(profile, { recursive: true, force: true });
}

const passed = results.filter((r) => r[1]).length, failed = results.length - passed;
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
