// The renderer's thread: loads litpipe_wasm.wasm and answers the page's messages, one at a
// time, in order. The module's C ABI is described in crates/litpipe-wasm/src/lib.rs.
//
//   page -> worker  {type: 'render', params}      params: "key=value;key=value"
//                   {type: 'obj', text, name}     an OBJ file's text
//                   {type: 'mesh', bytes, name}   a mesh file's bytes (an ArrayBuffer): OBJ, PLY,
//                                                 STL, GLB or glTF, by the name's extension
//   worker -> page  {type: 'ready'} | {type: 'fatal', error}
//                   {type: 'frame', params, width, height, pixels, ms, triangles}
//                   {type: 'render-error', params, error}
//                   {type: 'obj-loaded', name, error}   error is null on success

const WASM_URL = 'litpipe_wasm.wasm';
const encoder = new TextEncoder();
const decoder = new TextDecoder();

let wasmModule = null; // compiled once
let ex = null; // the instance's exports
let session = 0;
let loaded = null; // the last mesh file that loaded, as f(): re-sent after a restart
let fatal = false; // the module could not be loaded at all

async function compile() {
  const response = await fetch(WASM_URL);
  if (!response.ok) {
    throw new Error(`${WASM_URL}: HTTP ${response.status}; build it with scripts/build-wasm.sh`);
  }
  try {
    return await WebAssembly.compileStreaming(response.clone());
  } catch {
    // A server that does not send application/wasm: compile from the bytes instead.
    return WebAssembly.compile(await response.arrayBuffer());
  }
}

// A fresh instance and session; after a trap (a Rust panic aborts) the old one is unusable.
async function start() {
  const instance = await WebAssembly.instantiate(wasmModule, {});
  ex = instance.exports;
  session = ex.lp_session_new();
  if (!session) throw new Error('the renderer could not start');
  if (loaded !== null) loaded();
}

// Calls f(ptr, len) with `text` copied into the module's memory.
function withText(text, f) {
  const bytes = encoder.encode(text);
  const ptr = ex.lp_alloc(bytes.length);
  new Uint8Array(ex.memory.buffer, ptr, bytes.length).set(bytes);
  try {
    return f(ptr, bytes.length);
  } finally {
    ex.lp_free(ptr, bytes.length);
  }
}

// Calls f(ptr, len) with `bytes` (a Uint8Array) copied into the module's memory.
function withBytes(bytes, f) {
  const ptr = ex.lp_alloc(bytes.length);
  new Uint8Array(ex.memory.buffer, ptr, bytes.length).set(bytes);
  try {
    return f(ptr, bytes.length);
  } finally {
    ex.lp_free(ptr, bytes.length);
  }
}

function lastError() {
  const ptr = ex.lp_error_ptr(session);
  const len = ex.lp_error_len(session);
  return decoder.decode(new Uint8Array(ex.memory.buffer, ptr, len).slice());
}

function render(params) {
  const t0 = performance.now();
  if (withText(params, (p, n) => ex.lp_set(session, p, n)) !== 0 || ex.lp_render(session) !== 0) {
    return { type: 'render-error', params, error: lastError() };
  }
  const ms = performance.now() - t0;
  const width = ex.lp_width(session);
  const height = ex.lp_height(session);
  // Copy out now: the view dies when the memory grows.
  const pixels = new Uint8ClampedArray(ex.memory.buffer, ex.lp_pixels(session), 4 * width * height).slice();
  return { type: 'frame', params, width, height, pixels, ms, triangles: ex.lp_triangles(session) };
}

function loadObj(text, name) {
  const load = () => withText(text, (p, n) => ex.lp_load_obj(session, p, n));
  if (load() !== 0) return { type: 'obj-loaded', name, error: lastError() };
  loaded = load;
  return { type: 'obj-loaded', name, error: null };
}

function loadMesh(buffer, name) {
  const bytes = new Uint8Array(buffer);
  const load = () => withText(name, (np, nn) => withBytes(bytes, (p, n) => ex.lp_load_mesh(session, np, nn, p, n)));
  if (load() !== 0) return { type: 'obj-loaded', name, error: lastError() };
  loaded = load;
  return { type: 'obj-loaded', name, error: null };
}

async function handle(msg) {
  let reply;
  try {
    if (msg.type === 'obj') reply = loadObj(msg.text, msg.name);
    else if (msg.type === 'mesh') reply = loadMesh(msg.bytes, msg.name);
    else reply = render(msg.params);
  } catch (e) {
    // A trap inside the module: report it and start over with a clean instance.
    const error = `renderer crashed (${e.message}); restarted`;
    reply = msg.type === 'obj' || msg.type === 'mesh'
      ? { type: 'obj-loaded', name: msg.name, error }
      : { type: 'render-error', params: msg.params, error };
    try {
      await start();
    } catch (e2) {
      fatal = true;
      postMessage({ type: 'fatal', error: String(e2.message || e2) });
      return;
    }
  }
  if (reply.type === 'frame') postMessage(reply, [reply.pixels.buffer]);
  else postMessage(reply);
}

// Messages that arrive before the module is ready wait in this queue; afterwards too, so that
// they are handled strictly in order even though restarting is asynchronous.
let queue = (async () => {
  wasmModule = await compile();
  await start();
  postMessage({ type: 'ready' });
})().catch((e) => {
  fatal = true;
  postMessage({ type: 'fatal', error: String(e.message || e) });
});

onmessage = (event) => {
  queue = queue.then(() => (fatal ? undefined : handle(event.data)));
};
