// The page: controls -> a parameter string -> the worker renders -> the canvas shows it.
//
// The parameter string ("key=value;key=value", keys documented in
// crates/litpipe-wasm/src/session.rs) is the whole state of a frame: the browser test renders
// the same string natively and compares the canvas with it.

const $ = (id) => document.getElementById(id);
const view = $('view');
const overlay = $('overlay');
const viewCtx = view.getContext('2d');
const overlayCtx = overlay.getContext('2d');
const profile = $('profile');
const profileCtx = profile.getContext('2d');
const stats = $('stats');
const message = $('message');

// ---------------------------------------------------------------------------------------------
// State

const LIGHT_DISTANCE = 3; // from the object's centre; the object fits the unit sphere
const FOV = 35; // degrees, the session's default

const DEFAULTS = {
  size: 512,
  object: 'teapot',
  normals: 'file',
  shading: 'phong',
  interpolation: 'perspective',
  samples: 4,
  specular: 'phong',
  view: 'color',
  ka: 0.15,
  kd: 0.7,
  ks: 0.5,
  n: 40,
  att: [1, 0, 0],
  color: '#cc4026',
  lightColor: '#ffffff',
  light: [1.5, 2, 2.5],
  light2: false,
  light2Position: [-3, 0.5, 1],
  yaw: 20,
  pitch: 20,
  distance: 3.8,
  profile: false,
};

const rad = (deg) => (deg * Math.PI) / 180;
const round = (x, digits = 4) => String(Number(x.toFixed(digits)));
const vec = (v) => v.map((x) => round(x)).join(',');
const hexToLinear = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255);

const PRESETS = {
  default: { note: '' },
  'gouraud-highlight': {
    object: 'sphere_coarse', shading: 'gouraud', ka: 0.1, kd: 0.6, ks: 0.9, n: 200,
    yaw: 5, pitch: 0, distance: 4.2,
    // Eye at 5 degrees and light at 25 degrees around the sphere put the highlight near 15
    // degrees on the equator: between two meridians and two circles of latitude, in the
    // middle of a face.
    light: [3 * Math.sin(rad(25)), 0, 3 * Math.cos(rad(25))],
    note: 'A coarse sphere with a tight highlight (n = 200) that falls inside a face. Gouraud shading evaluates the equation at the vertices only, all of them far from the highlight, so it is lost. Switch the shading to Phong to see it.',
  },
  'mach-bands': {
    object: 'cylinder', shading: 'flat', ka: 0.1, kd: 0.9, ks: 0, yaw: 0, pitch: 0, distance: 3.6,
    // A far light, nearly directional, so that both triangles of a facet get the same colour.
    light: [-14, 3, 16], profile: true,
    note: 'Flat shading gives each facet a single intensity: the profile under the image is a staircase, yet the eye sees a brighter band at the bright side of each step and a darker one at the dark side (Mach bands, lateral inhibition). Gouraud shading removes the steps but keeps visible kinks at the edges.',
  },
  'screen-space': {
    object: 'plane', shading: 'phong', interpolation: 'screen', view: 'checker', ka: 0.2, kd: 0.8,
    ks: 0.3, n: 20, yaw: 30, pitch: 16, distance: 2.1, light: [0, 0.6, 0.2], att: [1, 0, 0.5],
    note: 'A square of two large triangles seen at a grazing angle, with a checker drawn from the interpolated surface position. Interpolating linearly in screen space ignores the perspective divide: the checker bends and kinks along the diagonal. Switch the interpolation to perspective-correct to straighten it.',
  },
  't-junction': {
    object: 'tjunction', shading: 'gouraud', ka: 0.12, kd: 0.65, ks: 0.8, n: 60, yaw: 0, pitch: 0,
    distance: 2.9, light: [3 * Math.sin(rad(25)), 0, 3 * Math.cos(rad(25))],
    note: 'The upper half of this patch is refined, the lower half is not: the extra vertices on the boundary are T-junctions, on an edge of the lower triangles but not their vertices. Gouraud shading lights the T-vertices, while the lower triangles only interpolate between the ends of their edge: a seam along the boundary. Phong shading hides it.',
  },
};

let state = structuredClone(DEFAULTS);

function paramString(s = state) {
  const parts = {
    width: s.size,
    height: s.size,
    object: s.object,
    normals: s.normals,
    shading: s.shading,
    interpolation: s.interpolation,
    samples: s.samples,
    specular: s.specular,
    view: s.view,
    ka: round(s.ka),
    kd: round(s.kd),
    ks: round(s.ks),
    n: round(s.n),
    attenuation: vec(s.att),
    color: vec(hexToLinear(s.color)),
    light_color: vec(hexToLinear(s.lightColor)),
    light: vec(s.light),
    light2: s.light2 ? 1 : 0,
    light2_position: vec(s.light2Position),
    yaw: round(s.yaw),
    pitch: round(s.pitch),
    distance: round(s.distance),
  };
  return Object.entries(parts).map(([k, v]) => `${k}=${v}`).join(';');
}

// ---------------------------------------------------------------------------------------------
// Camera geometry, as the session computes it (orbit around the origin, y up)

function cameraBasis(s = state) {
  const y = rad(s.yaw);
  const p = rad(s.pitch);
  const back = [Math.cos(p) * Math.sin(y), Math.sin(p), Math.cos(p) * Math.cos(y)];
  const right = normalize(cross([0, 1, 0], back));
  const up = cross(back, right);
  return { back, right, up, eye: back.map((c) => c * s.distance) };
}
function cross(a, b) {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}
function dot(a, b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
function normalize(a) {
  const l = Math.hypot(...a) || 1;
  return a.map((c) => c / l);
}

// A light placed by a point of the image: (u, v) in [-1, 1] picks a direction on the half
// sphere facing the camera (its rim outside the unit disc), at LIGHT_DISTANCE from the centre.
function lightFromImage(u, v) {
  const r = Math.hypot(u, v);
  if (r > 1) [u, v] = [u / r, v / r];
  const z = Math.sqrt(Math.max(0, 1 - u * u - v * v));
  const { right, up, back } = cameraBasis();
  return [0, 1, 2].map((i) => LIGHT_DISTANCE * (u * right[i] + v * up[i] + z * back[i]));
}

// Where a world point appears on the canvas, or null behind the eye.
function project(p) {
  const { right, up, back, eye } = cameraBasis();
  const rel = p.map((c, i) => c - eye[i]);
  const depth = -dot(rel, back);
  if (depth < 0.05) return null;
  const t = Math.tan(rad(FOV) / 2);
  const x = dot(rel, right) / (depth * t);
  const y = dot(rel, up) / (depth * t);
  return [((x + 1) / 2) * overlay.width, ((1 - y) / 2) * overlay.height];
}

// ---------------------------------------------------------------------------------------------
// The worker

const worker = new Worker('worker.js');
let ready = false;
// Frames requested and not yet shown. Two may be outstanding, so that the worker starts the
// next frame while the page shows the last one; newer parameters replace waiting ones.
const MAX_IN_FLIGHT = 2;
let inFlight = 0;
let pending = null; // params waiting for the worker
let lastSent = null;
let shownParams = null; // the params of the frame on the canvas
let framesShown = 0;
let lastFrame = null;
let idleWaiters = [];
const sentAt = new Map(); // params -> when they were sent
const frameTimes = [];

function requestRender() {
  pending = paramString();
  pump();
}

function pump() {
  if (!ready || inFlight >= MAX_IN_FLIGHT || pending === null) return settle();
  if (pending === lastSent) {
    pending = null;
    return settle();
  }
  lastSent = pending;
  inFlight += 1;
  sentAt.set(pending, performance.now());
  worker.postMessage({ type: 'render', params: pending });
  pending = null;
}

function settle() {
  if (ready && inFlight === 0 && pending === null) {
    for (const resolve of idleWaiters.splice(0)) resolve();
  }
}

worker.onmessage = ({ data }) => {
  switch (data.type) {
    case 'ready':
      ready = true;
      pump();
      break;
    case 'fatal':
      showMessage(`The renderer could not start: ${data.error}`);
      console.error('litpipe:', data.error);
      ready = true; // nothing will render; let waiters go
      inFlight = 0;
      pending = null;
      settle();
      break;
    case 'frame':
      inFlight -= 1;
      showFrame(data);
      pump();
      break;
    case 'render-error':
      inFlight -= 1;
      sentAt.delete(data.params);
      showMessage(data.error);
      pump();
      break;
    case 'obj-loaded':
      objLoaded(data);
      break;
  }
};
worker.onerror = (event) => {
  console.error('litpipe worker:', event.message);
  showMessage(`The renderer failed: ${event.message}`);
};

function showFrame(frame) {
  const now = performance.now();
  if (view.width !== frame.width || view.height !== frame.height) {
    view.width = overlay.width = frame.width;
    view.height = overlay.height = frame.height;
  }
  const image = new ImageData(frame.pixels, frame.width, frame.height);
  viewCtx.putImageData(image, 0, 0);
  lastFrame = frame;
  shownParams = frame.params;
  framesShown += 1;
  hideMessage();
  frameTimes.push(now);
  while (frameTimes.length && now - frameTimes[0] > 1000) frameTimes.shift();
  const latency = now - (sentAt.get(frame.params) ?? now);
  sentAt.delete(frame.params);
  const fps = frameTimes.length > 1
    ? ((frameTimes.length - 1) * 1000) / (now - frameTimes[0])
    : null;
  stats.textContent = [
    `${frame.width} × ${frame.height}`,
    `${frame.triangles.toLocaleString('en')} triangles`,
    `render ${frame.ms.toFixed(1)} ms`,
    `frame ${latency.toFixed(1)} ms`,
    fps && fps > 1 ? `${fps.toFixed(0)} fps` : null,
  ].filter(Boolean).join(' · ');
  drawOverlay();
  drawProfile();
}

function showMessage(text) {
  message.textContent = text;
  message.hidden = false;
}
function hideMessage() {
  message.hidden = true;
}

// ---------------------------------------------------------------------------------------------
// Drawing on top of the image: the lights, and the scanline of the profile

function drawOverlay() {
  const ctx = overlayCtx;
  ctx.clearRect(0, 0, overlay.width, overlay.height);
  const scale = overlay.width / 512;
  if (state.profile) {
    const y = Math.floor(overlay.height / 2) + 0.5;
    ctx.save();
    ctx.setLineDash([6 * scale, 5 * scale]);
    ctx.strokeStyle = 'rgba(255, 255, 255, 0.55)';
    ctx.lineWidth = scale;
    ctx.beginPath();
    ctx.moveTo(0, y);
    ctx.lineTo(overlay.width, y);
    ctx.stroke();
    ctx.restore();
  }
  const lights = [[state.light, state.lightColor, '1']];
  if (state.light2) lights.push([state.light2Position, '#8fa6d9', '2']);
  for (const [position, color, label] of lights) {
    const p = project(position);
    if (!p) continue;
    // A ring, so that what is under the light stays visible.
    ctx.beginPath();
    ctx.arc(p[0], p[1], 7 * scale, 0, 2 * Math.PI);
    ctx.lineWidth = 3.5 * scale;
    ctx.strokeStyle = 'rgba(0, 0, 0, 0.6)';
    ctx.stroke();
    ctx.lineWidth = 1.75 * scale;
    ctx.strokeStyle = color;
    ctx.stroke();
    ctx.font = `${11 * scale}px system-ui, sans-serif`;
    ctx.fillStyle = 'rgba(255, 255, 255, 0.85)';
    ctx.fillText(label, p[0] + 10 * scale, p[1] - 8 * scale);
  }
}

function drawProfile() {
  const box = $('profile-box');
  box.hidden = !state.profile;
  if (!state.profile || !lastFrame) return;
  const { width, height, pixels } = lastFrame;
  const row = Math.floor(height / 2);
  const ctx = profileCtx;
  const W = profile.width;
  const H = profile.height;
  const pad = 8;
  ctx.fillStyle = '#0d0f14';
  ctx.fillRect(0, 0, W, H);
  ctx.strokeStyle = '#262b36';
  ctx.lineWidth = 1;
  for (const level of [0, 64, 128, 192, 255]) {
    const y = Math.round(H - pad - (level / 255) * (H - 2 * pad)) + 0.5;
    ctx.beginPath();
    ctx.moveTo(0, y);
    ctx.lineTo(W, y);
    ctx.stroke();
  }
  const channels = [
    [0, 'rgba(255, 96, 80, 0.9)'],
    [1, 'rgba(90, 220, 120, 0.9)'],
    [2, 'rgba(100, 150, 255, 0.9)'],
  ];
  for (const [c, color] of channels) {
    ctx.strokeStyle = color;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    for (let x = 0; x < width; x++) {
      const value = pixels[4 * (row * width + x) + c];
      const px = ((x + 0.5) / width) * W;
      const py = H - pad - (value / 255) * (H - 2 * pad);
      if (x === 0) ctx.moveTo(px, py);
      else ctx.lineTo(px, py);
    }
    ctx.stroke();
  }
}

// ---------------------------------------------------------------------------------------------
// Controls

const selects = {
  object: 'object',
  normals: 'normals',
  shading: 'shading',
  interpolation: 'interpolation',
  samples: 'samples',
  specular: 'specular',
  'view-mode': 'view',
};
// n spans 1..1000 on a logarithmic slider.
const nToSlider = (n) => Math.round((1000 * Math.log10(Math.max(1, n))) / 3);
const sliderToN = (t) => Math.round(10 ** ((3 * t) / 1000));
const sliders = {
  ka: { get: (s) => s.ka, set: (s, v) => (s.ka = v) },
  kd: { get: (s) => s.kd, set: (s, v) => (s.kd = v) },
  ks: { get: (s) => s.ks, set: (s, v) => (s.ks = v) },
  n: { get: (s) => nToSlider(s.n), set: (s, v) => (s.n = sliderToN(v)), show: (s) => s.n },
  'att-a': { get: (s) => s.att[0], set: (s, v) => (s.att[0] = v) },
  'att-b': { get: (s) => s.att[1], set: (s, v) => (s.att[1] = v) },
  'att-c': { get: (s) => s.att[2], set: (s, v) => (s.att[2] = v) },
};

function syncControls() {
  for (const [id, key] of Object.entries(selects)) $(id).value = state[key];
  for (const [id, slider] of Object.entries(sliders)) {
    $(id).value = slider.get(state);
    showSliderValue(id);
  }
  $('color').value = state.color;
  $('light-color').value = state.lightColor;
  $('light2').checked = state.light2;
  $('size').value = String(state.size);
  $('show-profile').checked = state.profile;
}

function showSliderValue(id) {
  const slider = sliders[id];
  const value = slider.show ? slider.show(state) : slider.get(state);
  document.querySelector(`output[for="${id}"]`).textContent = slider.show
    ? String(value)
    : Number(value).toFixed(2);
}

for (const [id, key] of Object.entries(selects)) {
  $(id).addEventListener('change', (e) => {
    state[key] = e.target.value;
    requestRender();
  });
}
for (const [id, slider] of Object.entries(sliders)) {
  $(id).addEventListener('input', (e) => {
    slider.set(state, Number(e.target.value));
    showSliderValue(id);
    requestRender();
  });
}
$('color').addEventListener('input', (e) => {
  state.color = e.target.value;
  requestRender();
});
$('light-color').addEventListener('input', (e) => {
  state.lightColor = e.target.value;
  requestRender();
});
$('light2').addEventListener('change', (e) => {
  state.light2 = e.target.checked;
  requestRender();
});
$('size').addEventListener('change', (e) => {
  state.size = Number(e.target.value);
  requestRender();
});
$('show-profile').addEventListener('change', (e) => {
  state.profile = e.target.checked;
  drawOverlay();
  drawProfile();
});

function applyPreset(name) {
  const { note, ...values } = PRESETS[name];
  state = { ...structuredClone(DEFAULTS), ...structuredClone(values) };
  const box = $('preset-note');
  box.textContent = note;
  box.hidden = !note;
  for (const b of document.querySelectorAll('[data-preset]')) {
    b.classList.toggle('active', b.dataset.preset === name && name !== 'default');
  }
  syncControls();
  drawOverlay();
  drawProfile();
  requestRender();
}
for (const button of document.querySelectorAll('[data-preset]')) {
  button.addEventListener('click', () => applyPreset(button.dataset.preset));
}

// ---------------------------------------------------------------------------------------------
// Mesh files (OBJ, PLY, STL, GLB, glTF with embedded data): drop on the image or pick one

let objName = null;
function loadObj(file) {
  file.arrayBuffer().then(
    (bytes) => worker.postMessage({ type: 'mesh', bytes, name: file.name }, [bytes]),
    (e) => showMessage(`${file.name}: ${e.message || e}`),
  );
}
function objLoaded({ name, error }) {
  if (error) {
    // The readers' messages start with the file's name already.
    showMessage(error.startsWith(`${name}:`) ? error : `${name}: ${error}`);
    return;
  }
  objName = name;
  const option = $('object').querySelector('option[value="obj"]');
  option.disabled = false;
  option.textContent = `File: ${name}`;
  state.object = 'obj';
  $('object').value = 'obj';
  lastSent = null; // same params, new mesh
  requestRender();
}
$('obj-file').addEventListener('change', (e) => {
  if (e.target.files.length) loadObj(e.target.files[0]);
});
const viewport = $('viewport');
viewport.addEventListener('dragover', (e) => {
  e.preventDefault();
  viewport.classList.add('dropping');
});
viewport.addEventListener('dragleave', () => viewport.classList.remove('dropping'));
viewport.addEventListener('drop', (e) => {
  e.preventDefault();
  viewport.classList.remove('dropping');
  const file = e.dataTransfer && e.dataTransfer.files[0];
  if (file) loadObj(file);
});

// ---------------------------------------------------------------------------------------------
// Pointer: drag the light, Shift-drag the second light, right- or Alt-drag to orbit, wheel zoom

let drag = null;
function imagePoint(e) {
  const r = view.getBoundingClientRect();
  return [((e.clientX - r.left) / r.width) * 2 - 1, 1 - ((e.clientY - r.top) / r.height) * 2];
}
function moveLight(e, which) {
  const [u, v] = imagePoint(e);
  const p = lightFromImage(u, v);
  if (which === 2) {
    state.light2Position = p;
    if (!state.light2) {
      state.light2 = true;
      $('light2').checked = true;
    }
  } else {
    state.light = p;
  }
  drawOverlay();
  requestRender();
}
view.addEventListener('contextmenu', (e) => e.preventDefault());
view.addEventListener('pointerdown', (e) => {
  e.preventDefault();
  view.setPointerCapture(e.pointerId);
  const orbit = e.button === 2 || e.button === 1 || e.altKey || e.ctrlKey || e.metaKey;
  drag = { mode: orbit ? 'orbit' : e.shiftKey ? 'light2' : 'light', x: e.clientX, y: e.clientY };
  if (!orbit) moveLight(e, e.shiftKey ? 2 : 1);
});
view.addEventListener('pointermove', (e) => {
  if (!drag) return;
  if (drag.mode === 'orbit') {
    state.yaw -= (e.clientX - drag.x) * 0.4;
    state.pitch = Math.max(-89, Math.min(89, state.pitch + (e.clientY - drag.y) * 0.4));
    drag.x = e.clientX;
    drag.y = e.clientY;
    drawOverlay();
    requestRender();
  } else {
    moveLight(e, drag.mode === 'light2' ? 2 : 1);
  }
});
const endDrag = () => (drag = null);
view.addEventListener('pointerup', endDrag);
view.addEventListener('pointercancel', endDrag);
view.addEventListener('wheel', (e) => {
  e.preventDefault();
  state.distance = Math.max(1.3, Math.min(20, state.distance * Math.exp(e.deltaY * 0.0015)));
  drawOverlay();
  requestRender();
}, { passive: false });

// ---------------------------------------------------------------------------------------------
// For tests and the console: the state, the parameter string and a promise for quiet.

window.litpipe = {
  get state() { return state; },
  paramString,
  get shownParams() { return shownParams; },
  get framesShown() { return framesShown; },
  get lastRenderMs() { return lastFrame ? lastFrame.ms : null; },
  get objName() { return objName; },
  idle: () => new Promise((resolve) => { idleWaiters.push(resolve); settle(); }),
  applyPreset,
};

syncControls();
requestRender();
