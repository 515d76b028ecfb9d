// viewer.js — mflm view: plays a baked radiosity animation (scene.glb + frames.json + its frame files) with three.js.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const BACKGROUND = [32, 32, 32];      // display value of the clear colour (tests/browser/view_check.mjs expects it)
const $ = (id) => document.getElementById(id);
const ui = { play: $('play'), slider: $('slider'), label: $('label'), filecam: $('filecam'), error: $('error') };

let resolveReady, rejectReady;
const ready = new Promise((resolve, reject) => { resolveReady = resolve; rejectReady = reject; });
ready.catch(() => {});                // the error is shown on the page; callers still see the rejection
window.mflm = { ready, frameCount: 0, setFrame: (n) => ready.then(() => showFrame(n)) };

let renderer, scene, camera, controls;
let info, tracks, frameCount = 1, fps = 24, firstFrame = 0, stride = 0;
// The frame data, a run of frames a file: fetched as they are shown, at most KEEP_CHUNKS held
// (an animation larger than the browser's memory still plays); at most two on their way, the
// wanted one and the next (a download no longer wanted is aborted).
const KEEP_CHUNKS = 4;
let chunks = [];                  // {file, first, count, buffer, loading, abort, used}
let wanted = -1;                  // the frame last asked for while its file was on its way
const center = new THREE.Vector3();
let radius = 1, walkSpeed = 1;
let frame = 0, playing = false, playStart = 0, follow = false, dirty = true, lastTick = 0;
const keys = new Set();           // walk keys held down
let fast = false;                 // shift held: walk 4x faster

function fail(err) {
  const msg = err && err.message ? err.message : String(err);
  console.error('mflm view: ' + msg);
  ui.error.textContent = 'mflm view: ' + msg;
  ui.error.style.display = 'block';
  rejectReady(err instanceof Error ? err : new Error(msg));
}

async function fetchFile(url, asJson, signal) {
  let r;
  try { r = await fetch(url, { signal }); } catch (e) {
    if (e.name === 'AbortError') throw e;
    throw new Error(`${url}: ${e.message}`);
  }
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status} ${r.statusText}`);
  return asJson ? r.json().catch((e) => { throw new Error(`${url}: ${e.message}`); }) : r.arrayBuffer();
}

// Throws unless `bytes` bytes from `offset` lie inside a frame's block of frameStride bytes.
function needBytes(what, offset, bytes) {
  if (!Number.isInteger(offset) || offset < 0 || offset + bytes > stride)
    throw new Error(`frames.json: ${what} (offset ${offset}, ${bytes} bytes) do not fit a frame's ` +
                    `${stride} bytes (frameStride)`);
}

// frames.json's chunks: consecutive runs covering frames 0 .. frameCount - 1, in order
function readChunks(list) {
  if (!Array.isArray(list) || list.length === 0) throw new Error('frames.json: no "chunks"');
  let next = 0;
  const out = list.map((c) => {
    if (typeof c.file !== 'string' || c.first !== next || !Number.isInteger(c.count) || c.count < 1)
      throw new Error(`frames.json: chunk ${JSON.stringify(c)} does not follow frame ${next}`);
    next += c.count;
    return { file: c.file, first: c.first, count: c.count, buffer: null, loading: null, abort: null, used: 0 };
  });
  if (next !== frameCount) throw new Error(`frames.json: the chunks hold ${next} of ${frameCount} frames`);
  return out;
}

function chunkOf(k) {                 // the chunk holding frame k (binary search)
  let lo = 0, hi = chunks.length - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (chunks[mid].first <= k) lo = mid; else hi = mid - 1; }
  return chunks[lo];
}

// Resolves once chunk c's file is held (asked for now: its use is now). Held files beyond
// KEEP_CHUNKS are let go, the least recently asked for first, never the shown frame's or the
// wanted one's.
function loadChunk(c) {
  c.used = performance.now();
  if (c.buffer) return Promise.resolve(c);
  if (!c.loading) {
    c.abort = new AbortController();
    c.loading = fetchFile(c.file, false, c.abort.signal).then((buffer) => {
      if (buffer.byteLength < c.count * stride)
        throw new Error(`${c.file}: ${buffer.byteLength} bytes, short of ${c.count} frames of ${stride}`);
      c.buffer = buffer;
      c.loading = c.abort = null;
      const keep = new Set([c, chunkOf(frame), wanted >= 0 ? chunkOf(wanted) : c]);
      const held = chunks.filter((x) => x.buffer && !keep.has(x)).sort((a, b) => b.used - a.used);
      for (const x of held.slice(Math.max(0, KEEP_CHUNKS - keep.size))) x.buffer = null;
      return c;
    }, (e) => { c.loading = c.abort = null; throw e; });
  }
  return c.loading;
}

// Aborts the downloads of every chunk but these.
function abortBut(...kept) {
  for (const x of chunks) if (x.abort && !kept.includes(x)) x.abort.abort();
}

const ignoreAbort = (e) => { if (!e || e.name !== 'AbortError') fail(e); };

function floats(buffer, offset, length) {   // little-endian float32s (copied when unaligned)
  return offset % 4 === 0 ? new Float32Array(buffer, offset, length)
                          : new Float32Array(buffer.slice(offset, offset + 4 * length));
}

function findMeshNode(root, name) {   // GLTFLoader keeps the node's own name in userData.name
  let hit = null;
  root.traverse((o) => { if (!hit && (o.userData.name === name || o.name === name)) hit = o; });
  if (!hit) throw new Error(`scene.glb has no node named "${name}"`);
  if (!hit.isMesh) throw new Error(`node "${name}" in scene.glb is not a mesh with one triangle primitive`);
  return hit;
}

function setupTracks(root) {
  const material = new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.FrontSide, toneMapped: false });
  root.traverse((o) => { if (o.isMesh) o.material = material; });
  const seen = new Set();
  const c = info.colors || {};
  return (info.meshes || []).map((m) => {
    const mesh = findMeshNode(root, m.name);
    if (seen.has(mesh.geometry)) mesh.geometry = mesh.geometry.clone();   // never share per-mesh colours
    const geom = mesh.geometry;
    seen.add(geom);
    const count = geom.attributes.position.count;
    if (count !== m.vertexCount)
      throw new Error(`${m.name}: frames.json says ${m.vertexCount} vertices, scene.glb has ${count}`);
    needBytes(`the colours of ${m.name}`, c.offset + 3 * m.firstVertex, 3 * count);
    const t = { mesh, first: m.firstVertex, matrix: m.matrix, positions: m.positions,
                color: new THREE.BufferAttribute(new Uint8Array(3 * count), 3, true), position: null };
    geom.setAttribute('color', t.color);
    if (t.positions) {
      needBytes(`the positions of ${m.name}`, t.positions.offset, 12 * count);
      t.position = new THREE.BufferAttribute(new Float32Array(3 * count), 3);
      geom.setAttribute('position', t.position);
    }
    if (t.matrix) {
      needBytes(`the matrix of ${m.name}`, t.matrix.offset, 64);
      if (mesh.parent !== root) root.attach(mesh);   // the file's matrices are world matrices
      mesh.matrixAutoUpdate = false;
    }
    return t;
  });
}

// Writes frame k into the scene (colours, node matrices, deformed positions, file camera) and the UI;
// when its file is not held yet, once it is (the frame asked for last wins).
function applyFrame(k) {
  const c = chunkOf(k), i = chunks.indexOf(c);
  const next = chunks.length > 1 && (playing || i + 1 < chunks.length) ? chunks[(i + 1) % chunks.length] : null;
  if (!c.buffer) {
    wanted = k;
    abortBut(c, next);
    loadChunk(c).then(() => { if (wanted === k) { wanted = -1; applyFrame(k); } }, ignoreAbort);
    return;
  }
  wanted = -1;                        // (a frame whose file was on its way is no longer asked for)
  loadChunk(c);                       // (marks it used)
  if (next && next !== c && k - c.first >= c.count / 2) loadChunk(next).catch(ignoreAbort);   // ahead of playback
  frame = k;
  const bin = c.buffer, block = (k - c.first) * stride;
  for (const t of tracks) {
    t.color.array.set(new Uint8Array(bin, block + info.colors.offset + 3 * t.first, t.color.array.length));
    t.color.needsUpdate = true;
    if (t.matrix) {
      t.mesh.matrix.fromArray(floats(bin, block + t.matrix.offset, 16));
      t.mesh.matrixWorldNeedsUpdate = true;
    }
    if (t.position) {
      t.position.array.set(floats(bin, block + t.positions.offset, t.position.array.length));
      t.position.needsUpdate = true;
      t.mesh.geometry.computeBoundingSphere();
      t.mesh.geometry.computeBoundingBox();
    }
  }
  if (follow) placeFileCamera(k);
  ui.slider.value = String(k);
  ui.label.textContent = `frame ${firstFrame + k} / ${firstFrame + frameCount - 1}`;
  dirty = true;
}

function render() {
  dirty = false;
  renderer.render(scene, camera);
}

const nextFrame = () => new Promise((resolve) => requestAnimationFrame(() => resolve()));

async function showFrame(n) {         // window.mflm.setFrame: resolves once frame n is on screen
  const k = Math.min(frameCount - 1, Math.max(0, Math.round(Number(n)) || 0));
  await loadChunk(chunkOf(k));
  applyFrame(k);
  if (playing) playStart = performance.now() - k * 1000 / fps;
  render();
  await nextFrame();
  await nextFrame();
}

// --- camera -------------------------------------------------------------------------------------

function makeCamera() {
  const c = info.camera;
  let far = c && c.zfar > 0 ? c.zfar : 0;
  if (!far) {                         // "infinite": far enough for every file camera position, and then some
    let reach = 3 * radius;
    for (const m of (c && c.matrices) || []) reach = Math.max(reach, Math.hypot(
      m[12] - center.x, m[13] - center.y, m[14] - center.z) + radius);
    far = 20 * reach;
  }
  const near = c && c.znear > 0 ? c.znear : radius / 1000;
  camera = c && c.orthographic ? new THREE.OrthographicCamera(-1, 1, 1, -1, near, far)
                               : new THREE.PerspectiveCamera(50, 1, near, far);
}

// Projection for the window's aspect, keeping all of the file camera's frame in view.
function fitProjection() {
  const c = info.camera, aspect = innerWidth / Math.max(1, innerHeight);
  if (camera.isPerspectiveCamera) {
    let tanHalf = Math.tan((c && c.yfov > 0 ? c.yfov : 0.8) / 2);
    if (c && c.aspect > 0 && aspect < c.aspect) tanHalf *= c.aspect / aspect;
    camera.fov = THREE.MathUtils.radToDeg(2 * Math.atan(tanHalf));
    camera.aspect = aspect;
  } else {
    let half = c.ymag > 0 ? c.ymag : radius;
    if (c.xmag > 0) half = Math.max(c.ymag > 0 ? c.ymag : 0, c.xmag / aspect);
    Object.assign(camera, { left: -half * aspect, right: half * aspect, top: half, bottom: -half });
  }
  camera.updateProjectionMatrix();
}

const tmpScale = new THREE.Vector3(), tmpDir = new THREE.Vector3();

function placeFileCamera(k) {
  new THREE.Matrix4().fromArray(info.camera.matrices[k]).decompose(camera.position, camera.quaternion, tmpScale);
  if (camera.zoom !== 1) { camera.zoom = 1; camera.updateProjectionMatrix(); }
  camera.updateMatrixWorld();
  retarget();
}

function retarget() {                 // orbit target: on the view axis, as far as the bounds' centre
  const d = Math.max(camera.position.distanceTo(center), radius * 0.05);
  controls.target.copy(camera.position).addScaledVector(camera.getWorldDirection(tmpDir), d);
}

function defaultView() {              // frame the bounds from the +Z/+Y diagonal
  const dist = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov) / 2) * 1.1;
  camera.position.copy(center).addScaledVector(new THREE.Vector3(0, 1, 1).normalize(), dist);
  camera.lookAt(center);
  controls.target.copy(center);
  controls.update();
}

function setFollow(on) {
  follow = on && !!info.camera;
  ui.filecam.checked = follow;
  if (follow) { fitProjection(); placeFileCamera(frame); dirty = true; }
}

// --- interaction ---------------------------------------------------------------------------------

const WALK = { KeyW: [0, 0, 1], ArrowUp: [0, 0, 1], KeyS: [0, 0, -1], ArrowDown: [0, 0, -1],
               KeyA: [-1, 0, 0], ArrowLeft: [-1, 0, 0], KeyD: [1, 0, 0], ArrowRight: [1, 0, 0],
               KeyQ: [0, -1, 0], KeyE: [0, 1, 0] };

function walk(dt, fast) {
  const forward = camera.getWorldDirection(new THREE.Vector3());
  const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0).normalize();
  const move = new THREE.Vector3();
  for (const code of keys) {
    const [x, y, z] = WALK[code];
    move.addScaledVector(right, x).addScaledVector(forward, z);
    move.y += y;                      // Q/E: world down/up
  }
  if (move.lengthSq() === 0) return;
  move.multiplyScalar(walkSpeed * (fast ? 4 : 1) * dt);
  camera.position.add(move);
  controls.target.add(move);
  controls.update();
  dirty = true;
}

function setPlaying(on) {
  playing = on && frameCount > 1;
  playStart = performance.now() - frame * 1000 / fps;
  ui.play.innerHTML = playing ? '&#10074;&#10074;' : '&#9654;';
}

function bindUi() {
  ui.slider.max = String(frameCount - 1);
  ui.label.style.minWidth = `${5 + 2 * String(firstFrame + frameCount - 1).length}ch`;   // no jitter while playing
  ui.play.addEventListener('click', () => { setPlaying(!playing); ui.play.blur(); });
  ui.slider.addEventListener('input', () => { setPlaying(false); applyFrame(Number(ui.slider.value)); });
  ui.slider.addEventListener('change', () => ui.slider.blur());
  ui.filecam.disabled = !info.camera;
  ui.filecam.addEventListener('change', () => { setFollow(ui.filecam.checked); ui.filecam.blur(); });
  controls.addEventListener('start', () => setFollow(false));
  controls.addEventListener('change', () => { dirty = true; });
  addEventListener('keydown', (e) => {
    fast = e.shiftKey;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.code === 'Space') { e.preventDefault(); if (!e.repeat) setPlaying(!playing); }
    else if (WALK[e.code]) { e.preventDefault(); keys.add(e.code); setFollow(false); }
  });
  addEventListener('keyup', (e) => { keys.delete(e.code); fast = e.shiftKey; if (e.code === 'Space') e.preventDefault(); });
  addEventListener('blur', () => keys.clear());
  addEventListener('resize', () => { renderer.setSize(innerWidth, innerHeight); fitProjection(); dirty = true; });
}

function tick(now) {
  requestAnimationFrame(tick);
  const dt = Math.min(0.1, Math.max(0, (now - lastTick) / 1000));
  lastTick = now;
  if (playing) {
    const k = Math.floor(Math.max(0, now - playStart) * fps / 1000 + 1e-6) % frameCount;
    if (k !== frame && k !== wanted) applyFrame(k);   // (a frame whose file is on its way: waited for)
  }
  if (keys.size) walk(dt, fast);
  if (dirty) render();
}

// --- start ---------------------------------------------------------------------------------------

async function main() {
  const [gltf, json] = await Promise.all([
    new GLTFLoader().loadAsync('scene.glb').catch((e) => { throw new Error(`scene.glb: ${e.message || e}`); }),
    fetchFile('frames.json', true)]);
  info = json;
  if (info.format !== 'mflm-view 2') throw new Error(`frames.json: unknown format "${info.format}"`);
  if (!Number.isInteger(info.frameCount) || info.frameCount < 1) throw new Error('frames.json: bad frameCount');
  frameCount = info.frameCount;
  stride = info.frameStride;
  if (!Number.isInteger(stride) || stride < 1) throw new Error('frames.json: bad frameStride');
  chunks = readChunks(info.chunks);
  const firstChunk = loadChunk(chunks[0]);
  fps = info.fps > 0 ? info.fps : 24;
  firstFrame = info.firstFrame || 0;
  if (info.camera && (!Array.isArray(info.camera.matrices) || info.camera.matrices.length !== frameCount))
    throw new Error(`frames.json: camera.matrices must hold ${frameCount} matrices`);

  renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;   // stored colours are display values: no conversion
  renderer.toneMapping = THREE.NoToneMapping;
  renderer.setPixelRatio(Math.min(devicePixelRatio, 2));
  renderer.setSize(innerWidth, innerHeight);
  document.body.prepend(renderer.domElement);
  scene = new THREE.Scene();
  scene.background = new THREE.Color().setRGB(...BACKGROUND.map((v) => v / 255), THREE.LinearSRGBColorSpace);
  scene.add(gltf.scene);
  tracks = setupTracks(gltf.scene);

  const box = new THREE.Box3();
  const b = info.bounds;
  if (b && b.min && b.max && b.min.every((v, i) => v <= b.max[i])) box.set(new THREE.Vector3(...b.min), new THREE.Vector3(...b.max));
  else box.setFromObject(gltf.scene);
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
  box.getCenter(center);
  radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-3);
  walkSpeed = radius * 0.5;           // per second; shift walks 4x faster

  makeCamera();
  controls = new OrbitControls(camera, renderer.domElement);
  controls.screenSpacePanning = true;
  fitProjection();
  if (info.camera) setFollow(true); else { setFollow(false); defaultView(); }
  bindUi();
  window.mflm.frameCount = frameCount;
  await firstChunk;
  applyFrame(0);
  render();
  await nextFrame();
  await nextFrame();
  resolveReady();
  requestAnimationFrame((t) => { lastTick = t; tick(t); });
}

main().catch(fail);
