// The browser test of the litpipe page, run by scripts/test-browser.sh with node's test runner.
//
// Headless Chromium loads the page from a static server, the test moves sliders, switches
// modes, drags on the image, drops mesh files (OBJ, binary STL, binary PLY; a glTF whose
// buffer is missing must show an error) and applies the presets; after each step it
// reads the canvas and compares it with the native render of the same parameter string
// (examples/native_ref.rs): every channel must be within 1/255. It also measures the frame
// rate of a slider drag, checks that the page logged no console errors, and saves a
// screenshot.
//
// Environment: LITPIPE_URL (the page), LITPIPE_NATIVE_REF (the native_ref binary),
// LITPIPE_SCREENSHOT (where to save the screenshot), CHROMIUM (default /usr/bin/chromium).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

const URL = process.env.LITPIPE_URL ?? 'http://127.0.0.1:8123/';
const NATIVE_REF = process.env.LITPIPE_NATIVE_REF;
const SCREENSHOT = process.env.LITPIPE_SCREENSHOT;
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const TOLERANCE = 1; // per channel, out of 255

let context;
let page;
let tmp;
const consoleErrors = [];
let objFile = null;
let comparisons = 0;
let identical = 0;

before(async () => {
  assert.ok(NATIVE_REF && fs.existsSync(NATIVE_REF), 'LITPIPE_NATIVE_REF must name the native_ref binary');
  tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'litpipe-browser-'));
  context = await chromium.launchPersistentContext(path.join(tmp, 'profile'), {
    executablePath: CHROMIUM,
    headless: true,
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--no-first-run',
    ],
    viewport: { width: 1240, height: 940 },
  });
  page = context.pages()[0] ?? (await context.newPage());
  page.on('console', (m) => {
    if (m.type() === 'error') consoleErrors.push(m.text());
  });
  page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
  await page.goto(URL);
  await page.waitForFunction(() => window.litpipe && window.litpipe.framesShown > 0, null, { timeout: 30_000 });
});

after(async () => {
  await context?.close();
  if (tmp) fs.rmSync(tmp, { recursive: true, force: true });
});

const idle = () => page.evaluate(() => window.litpipe.idle());

// The canvas, once the page is quiet, with the parameters of the frame it shows.
async function canvas() {
  return page.evaluate(async () => {
    await window.litpipe.idle();
    const c = document.getElementById('view');
    const data = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let binary = '';
    for (let i = 0; i < data.length; i += 0x8000) {
      binary += String.fromCharCode.apply(null, data.subarray(i, i + 0x8000));
    }
    return {
      params: window.litpipe.shownParams,
      current: window.litpipe.paramString(),
      width: c.width,
      height: c.height,
      rgba: btoa(binary),
    };
  });
}

function nativeRender(params, obj) {
  const out = path.join(tmp, `ref-${comparisons}.rgba`);
  const args = [...(obj ? ['--mesh', obj] : []), params, out];
  const run = spawnSync(NATIVE_REF, args, { encoding: 'utf8' });
  assert.equal(run.status, 0, `native_ref failed: ${run.stderr}`);
  return fs.readFileSync(out);
}

// Compares the canvas with the native render of the parameters it shows.
async function expectNative(label) {
  const shot = await canvas();
  assert.equal(shot.params, shot.current, `${label}: the canvas shows the current parameters`);
  const browser = Buffer.from(shot.rgba, 'base64');
  const obj = /(^|;)object=obj(;|$)/.test(shot.params) ? objFile : null;
  const native = nativeRender(shot.params, obj);
  comparisons += 1;
  assert.equal(browser.length, native.length, `${label}: image sizes differ`);
  let worst = 0;
  let differing = 0;
  let where = -1;
  for (let i = 0; i < native.length; i++) {
    const d = Math.abs(browser[i] - native[i]);
    if (d > 0) differing += 1;
    if (d > worst) [worst, where] = [d, i];
  }
  if (differing === 0) identical += 1;
  else console.log(`${label}: ${differing} channels differ by at most ${worst}`);
  const pixel = where >= 0 ? Math.floor(where / 4) : -1;
  assert.ok(
    worst <= TOLERANCE,
    `${label}: channel off by ${worst} at pixel (${pixel % shot.width}, ${Math.floor(pixel / shot.width)}); ${differing} channels differ; params ${shot.params}`,
  );
  // A blank or single-colour canvas would compare equal too easily: require some image.
  const distinct = new Set();
  for (let i = 0; i < browser.length && distinct.size < 8; i += 4 * 97) {
    distinct.add((browser[i] << 16) | (browser[i + 1] << 8) | browser[i + 2]);
  }
  assert.ok(distinct.size >= 2, `${label}: the canvas is blank; params ${shot.params}`);
  return shot.params;
}

async function setRange(id, value) {
  await page.fill(`#${id}`, String(value));
}
async function setColor(id, hex) {
  await page.evaluate(([id, hex]) => {
    const el = document.getElementById(id);
    el.value = hex;
    el.dispatchEvent(new Event('input', { bubbles: true }));
  }, [id, hex]);
}
const state = () => page.evaluate(() => structuredClone(window.litpipe.state));

test('the page renders the default teapot like the native renderer', async () => {
  const params = await expectNative('default');
  assert.match(params, /object=teapot/);
  assert.match(params, /shading=phong/);
  // Anti-aliased by default, as peers' screenshots are.
  assert.match(params, /samples=4/);
});

test('sliders change the material and the attenuation', async () => {
  await setRange('ks', 0.85);
  await setRange('n', 700); // logarithmic: 10^(3 * 0.7) = 126
  await setRange('ka', 0.3);
  await setRange('kd', 0.55);
  let params = await expectNative('ka, kd, ks, n');
  assert.match(params, /ka=0\.3;kd=0\.55;ks=0\.85;n=126;/);
  await setRange('att-b', 0.3);
  await setRange('att-c', 0.12);
  params = await expectNative('attenuation');
  assert.match(params, /attenuation=1,0\.3,0\.12;/);
});

test('shading, interpolation, anti-aliasing and specular selectors', async () => {
  for (const [id, value] of [
    ['shading', 'gouraud'],
    ['shading', 'flat'],
    ['interpolation', 'screen'],
    ['shading', 'phong'],
    ['specular', 'blinn'],
    ['interpolation', 'perspective'],
    ['samples', '1'],
    ['samples', '16'],
    ['samples', '4'],
  ]) {
    await page.selectOption(`#${id}`, value);
    const params = await expectNative(`${id}=${value}`);
    assert.match(params, new RegExp(`${id}=${value}`));
  }
});

test('the image size selector', async () => {
  await page.selectOption('#size', '256');
  const params = await expectNative('size 256');
  assert.match(params, /width=256;height=256/);
  await page.selectOption('#size', '512');
  await expectNative('size 512');
});

test('a parameter the renderer rejects is reported on the image, and the page recovers', async () => {
  await setRange('att-a', 0);
  await setRange('att-b', 0);
  await setRange('att-c', 0);
  await idle();
  assert.match(await page.textContent('#message'), /attenuation a,b,c must not all be 0/);
  assert.ok(await page.isVisible('#message'));
  await setRange('att-a', 1);
  await expectNative('attenuation restored');
  assert.ok(!(await page.isVisible('#message')), 'the message goes with the next frame');
});

test('colour pickers set the object and light colours', async () => {
  await setColor('color', '#3366cc');
  await setColor('light-color', '#ffe0b0');
  const params = await expectNative('colours');
  assert.match(params, /color=0\.2,0\.4,0\.8;/);
});

test('AOV views: ambient, diffuse, specular, normals, depth, checker', async () => {
  for (const v of ['ambient', 'diffuse', 'specular', 'normal', 'depth', 'checker', 'color']) {
    await page.selectOption('#view-mode', v);
    const params = await expectNative(`view=${v}`);
    assert.match(params, new RegExp(`view=${v}`));
  }
});

test('objects and normals', async () => {
  for (const object of ['sphere_coarse', 'icosphere', 'torus', 'cube', 'cylinder', 'sphere_fine']) {
    await page.selectOption('#object', object);
    await expectNative(`object=${object}`);
  }
  await page.selectOption('#normals', 'face');
  await expectNative('normals=face');
  await page.selectOption('#normals', 'file');
  await page.selectOption('#object', 'teapot');
});

test('dragging moves the light, right-drag orbits, the wheel zooms, Shift-drag the second light', async () => {
  const box = await page.locator('#view').boundingBox();
  const at = (fx, fy) => [box.x + fx * box.width, box.y + fy * box.height];
  const before = await state();

  await page.mouse.move(...at(0.5, 0.5));
  await page.mouse.down();
  for (let i = 1; i <= 8; i++) await page.mouse.move(...at(0.5 - 0.04 * i, 0.5 - 0.03 * i));
  await page.mouse.up();
  const lit = await state();
  assert.notDeepEqual(lit.light, before.light, 'the light moved');
  await expectNative('light drag');

  await page.mouse.move(...at(0.5, 0.5));
  await page.mouse.down({ button: 'right' });
  for (let i = 1; i <= 6; i++) await page.mouse.move(...at(0.5 + 0.03 * i, 0.5 + 0.02 * i));
  await page.mouse.up({ button: 'right' });
  const orbited = await state();
  assert.ok(orbited.yaw < before.yaw && orbited.pitch > before.pitch, 'the camera orbited');
  assert.deepEqual(orbited.light, lit.light, 'orbiting leaves the light');
  await expectNative('orbit');

  await page.mouse.move(...at(0.5, 0.5));
  await page.mouse.wheel(0, 240);
  await page.waitForFunction((d) => window.litpipe.state.distance > d, before.distance);
  await expectNative('zoom');

  await page.keyboard.down('Shift');
  await page.mouse.move(...at(0.8, 0.4));
  await page.mouse.down();
  await page.mouse.move(...at(0.85, 0.45));
  await page.mouse.up();
  await page.keyboard.up('Shift');
  const second = await state();
  assert.equal(second.light2, true, 'Shift-drag turns the second light on');
  assert.deepEqual(second.light, orbited.light, 'Shift-drag leaves the first light');
  await expectNative('second light');

  await page.uncheck('#light2');
  const params = await expectNative('second light off');
  assert.match(params, /light2=0/);
});

test('the lecture presets', async () => {
  for (const preset of ['gouraud-highlight', 'mach-bands', 'screen-space', 't-junction']) {
    await page.click(`[data-preset="${preset}"]`);
    await expectNative(`preset ${preset}`);
    assert.ok(await page.isVisible('#preset-note'), `${preset} explains itself`);
  }
  // Mach bands plots the middle scanline; the others do not.
  await page.click('[data-preset="mach-bands"]');
  await idle();
  assert.ok(await page.isVisible('#profile'), 'the Mach band preset shows the profile');
  const steps = await page.evaluate(() => {
    const c = document.getElementById('view');
    const row = c.getContext('2d').getImageData(0, c.height >> 1, c.width, 1).data;
    const levels = new Set();
    for (let x = 0; x < c.width; x++) levels.add(row[4 * x]);
    return levels.size;
  });
  assert.ok(steps >= 5 && steps <= 20, `flat shading gives a staircase of a few levels, got ${steps}`);
  // Phong instead of Gouraud brings back the highlight the Gouraud preset misses.
  await page.click('[data-preset="gouraud-highlight"]');
  const peak = async () => page.evaluate(async () => {
    await window.litpipe.idle();
    const c = document.getElementById('view');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let best = 0;
    for (let i = 0; i < d.length; i += 4) best = Math.max(best, d[i + 1]);
    return best;
  });
  const gouraud = await peak();
  await page.selectOption('#shading', 'phong');
  const phong = await peak();
  assert.ok(phong > gouraud + 60, `the highlight appears with Phong shading (${gouraud} -> ${phong})`);
});

test('an OBJ file dropped on the image becomes the object', async () => {
  // An octahedron with one quad split by the loader: faces as polygons, no normals.
  const obj = [
    '# octahedron',
    'v 1 0 0', 'v -1 0 0', 'v 0 1 0', 'v 0 -1 0', 'v 0 0 1', 'v 0 0 -1',
    'f 1 3 5', 'f 3 2 5', 'f 2 4 5', 'f 4 1 5',
    'f 3 1 6', 'f 2 3 6', 'f 4 2 6', 'f 1 4 6',
    '',
  ].join('\n');
  objFile = path.join(tmp, 'octahedron.obj');
  fs.writeFileSync(objFile, obj);
  await page.click('[data-preset="default"]');
  await page.evaluate((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'octahedron.obj', { type: 'text/plain' }));
    const target = document.getElementById('viewport');
    target.dispatchEvent(new DragEvent('dragover', { dataTransfer: dt, bubbles: true, cancelable: true }));
    target.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, obj);
  await page.waitForFunction(() => window.litpipe.objName === 'octahedron.obj');
  const params = await expectNative('OBJ drop');
  assert.match(params, /object=obj/);
  await page.selectOption('#shading', 'gouraud');
  await page.selectOption('#normals', 'average');
  await expectNative('OBJ, Gouraud, averaged normals');
});

// Drops a file with these bytes on the image, as a user's drag from the desktop does.
async function dropFile(name, bytes) {
  await page.evaluate(
    ([name, b64]) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const dt = new DataTransfer();
      dt.items.add(new File([bytes], name, { type: 'application/octet-stream' }));
      const target = document.getElementById('viewport');
      target.dispatchEvent(new DragEvent('dragover', { dataTransfer: dt, bubbles: true, cancelable: true }));
      target.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
    },
    [name, Buffer.from(bytes).toString('base64')],
  );
}

// A UV sphere of radius 1 (segments x rings), as positions and counter-clockwise triangles.
function uvSphere(segments, rings) {
  const positions = [];
  for (let r = 0; r <= rings; r++) {
    const phi = (Math.PI * r) / rings;
    for (let s = 0; s < segments; s++) {
      const theta = (2 * Math.PI * s) / segments;
      positions.push([Math.sin(phi) * Math.cos(theta), Math.cos(phi), -Math.sin(phi) * Math.sin(theta)]);
    }
  }
  const triangles = [];
  const at = (r, s) => r * segments + (s % segments);
  for (let r = 0; r < rings; r++) {
    for (let s = 0; s < segments; s++) {
      const [a, b, c, d] = [at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s + 1)];
      if (r > 0) triangles.push([a, b, d]);
      if (r < rings - 1) triangles.push([d, b, c]);
    }
  }
  return { positions, triangles };
}

// A binary STL of the triangles (facet normals zero, as many writers leave them).
function binaryStl({ positions, triangles }) {
  const buf = Buffer.alloc(84 + 50 * triangles.length);
  buf.write('litpipe browser test', 0, 'latin1');
  buf.writeUInt32LE(triangles.length, 80);
  triangles.forEach((t, i) => {
    const o = 84 + 50 * i;
    t.forEach((v, k) => positions[v].forEach((x, j) => buf.writeFloatLE(x, o + 12 + 12 * k + 4 * j)));
  });
  return buf;
}

// A binary little-endian PLY with uchar vertex colours.
function binaryPly({ positions, triangles }) {
  const header = [
    'ply', 'format binary_little_endian 1.0', `element vertex ${positions.length}`,
    'property float x', 'property float y', 'property float z',
    'property uchar red', 'property uchar green', 'property uchar blue',
    `element face ${triangles.length}`, 'property list uchar int vertex_indices', 'end_header', '',
  ].join('\n');
  const body = Buffer.alloc(15 * positions.length + 13 * triangles.length);
  positions.forEach((p, i) => {
    p.forEach((x, j) => body.writeFloatLE(x, 15 * i + 4 * j));
    p.forEach((x, j) => body.writeUInt8(Math.round(127.5 * (x + 1)), 15 * i + 12 + j));
  });
  triangles.forEach((t, i) => {
    const o = 15 * positions.length + 13 * i;
    body.writeUInt8(3, o);
    t.forEach((v, k) => body.writeInt32LE(v, o + 1 + 4 * k));
  });
  return Buffer.concat([Buffer.from(header, 'latin1'), body]);
}

test('binary STL and PLY files dropped on the image render as natively', async () => {
  await page.click('[data-preset="default"]');
  const sphere = uvSphere(24, 12);
  for (const [name, bytes] of [['sphere.stl', binaryStl(sphere)], ['sphere.ply', binaryPly(sphere)]]) {
    objFile = path.join(tmp, name);
    fs.writeFileSync(objFile, bytes);
    await dropFile(name, bytes);
    await page.waitForFunction((n) => window.litpipe.objName === n, name);
    const params = await expectNative(`${name} drop`);
    assert.match(params, /object=obj/);
    assert.ok(!(await page.isVisible('#message')), `${name}: no error is shown`);
    assert.match(await page.textContent('#object option[value="obj"]'), new RegExp(`File: ${name}`));
    assert.match(await page.textContent('#stats'), new RegExp(`${sphere.triangles.length} triangles`));
  }
  await page.selectOption('#shading', 'gouraud');
  await page.selectOption('#normals', 'average');
  await expectNative('PLY, Gouraud, averaged normals');
});

test('a glTF whose buffer is a separate file shows an error naming it', async () => {
  const gltf = JSON.stringify({
    asset: { version: '2.0' },
    buffers: [{ uri: 'triangle-data.bin', byteLength: 36 }],
    bufferViews: [{ buffer: 0, byteLength: 36 }],
    accessors: [{ bufferView: 0, componentType: 5126, count: 3, type: 'VEC3', min: [0, 0, 0], max: [1, 1, 0] }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0 } }] }],
    nodes: [{ mesh: 0 }],
    scenes: [{ nodes: [0] }],
    scene: 0,
  });
  const before = await page.evaluate(() => window.litpipe.objName);
  await dropFile('triangle.gltf', Buffer.from(gltf));
  await page.waitForFunction(() => !document.getElementById('message').hidden);
  const message = await page.textContent('#message');
  assert.match(message, /^triangle\.gltf: .*triangle-data\.bin/);
  assert.doesNotMatch(message, /triangle\.gltf: triangle\.gltf/, 'the file is named once');
  assert.equal(await page.evaluate(() => window.litpipe.objName), before, 'the previous mesh stays');
  // An unknown extension is refused with the formats the page reads.
  await dropFile('model.fbx', Buffer.from('not a mesh'));
  await page.waitForFunction(() => /model\.fbx/.test(document.getElementById('message').textContent));
  assert.match(await page.textContent('#message'), /\.ply/);
});

test('frame rate of a slider drag (teapot, Phong, 512 x 512)', async (t) => {
  await page.click('[data-preset="default"]');
  await idle();
  // A real drag of the ks slider's thumb with the mouse.
  const slider = await page.locator('#ks').boundingBox();
  const y = slider.y + slider.height / 2;
  await page.mouse.move(slider.x + slider.width / 2, y);
  await page.mouse.down();
  for (let i = 1; i <= 20; i++) await page.mouse.move(slider.x + slider.width * (0.5 + 0.02 * i), y);
  await page.mouse.up();
  assert.ok((await state()).ks > 0.8, 'dragging the thumb moves ks');
  await expectNative('after a mouse drag of ks');

  // The same drag scripted in the page at the display's pace: a new ks on every animation
  // frame for 3 s, as a fast hand would give. The page drops the values it cannot render.
  const result = await page.evaluate(() => new Promise((resolve) => {
    const el = document.getElementById('ks');
    const frames0 = window.litpipe.framesShown;
    const renderMs = [];
    let inputs = 0;
    const t0 = performance.now();
    const step = (now) => {
      if (now - t0 < 3000) {
        const k = inputs % 120;
        el.value = String((20 + (k < 60 ? k : 120 - k)) / 100);
        el.dispatchEvent(new Event('input', { bubbles: true }));
        inputs += 1;
        if (window.litpipe.lastRenderMs !== null) renderMs.push(window.litpipe.lastRenderMs);
        requestAnimationFrame(step);
      } else {
        window.litpipe.idle().then(() => {
          const seconds = (performance.now() - t0) / 1000;
          renderMs.sort((a, b) => a - b);
          resolve({
            frames: window.litpipe.framesShown - frames0,
            inputs,
            seconds,
            medianRenderMs: renderMs[renderMs.length >> 1],
          });
        });
      }
    };
    requestAnimationFrame(step);
  }));
  const fps = result.frames / result.seconds;
  const inputRate = result.inputs / result.seconds;
  const line = `slider drag: ${result.frames} frames in ${result.seconds.toFixed(2)} s = ${fps.toFixed(1)} fps ` +
    `(input at ${inputRate.toFixed(0)} Hz); median render in the worker ${result.medianRenderMs.toFixed(1)} ms ` +
    `= ${(1000 / result.medianRenderMs).toFixed(0)} fps for rendering alone`;
  console.log(line);
  t.diagnostic(line);
  assert.ok(fps >= 5, `the page keeps up with a drag: ${fps.toFixed(1)} fps`);
  await expectNative('after the drag');
});

test('the page logged no console errors; screenshot', async () => {
  await page.click('[data-preset="mach-bands"]');
  await idle();
  if (SCREENSHOT) {
    fs.mkdirSync(path.dirname(SCREENSHOT), { recursive: true });
    await page.screenshot({ path: SCREENSHOT, fullPage: true });
    console.log(`screenshot: ${SCREENSHOT}`);
  }
  console.log(`${comparisons} canvas comparisons with the native renderer, ${identical} byte for byte identical`);
  assert.deepEqual(consoleErrors, []);
});
