#!/usr/bin/env node
// view_check.mjs — headless-Chromium check of an `mflm view` folder: loads the page, draws two frames, tests play.
//
// usage: node view_check.mjs DIR OUTPNG_PREFIX
//   Serves DIR on a free localhost port, opens index.html in headless Chromium (/usr/bin/chromium or $CHROMIUM,
//   WebGL through SwiftShader), waits for window.mflm.ready, draws frame 0 and the frame whose colours differ most
//   from it, saves PREFIX_a.png / PREFIX_b.png and checks that both show something and that they differ; checks
//   that play advances the slider and that walking (D key) leaves the file camera; validates scene.glb with
//   gltf-validator. Exit 0: pass, 1: fail (message on stderr), 77: no Chromium (skip).
// Needs the packages of package.json here (puppeteer-core, gltf-validator): `npm ci` in this folder, or
// NODE_PATH=<a folder where `npm ci` ran>/node_modules.

import fs from 'node:fs';
import http from 'node:http';
import { createRequire } from 'node:module';
import path from 'node:path';
import zlib from 'node:zlib';

const BACKGROUND = [32, 32, 32];   // viewer.js clear colour
const BG_TOLERANCE = 6;            // a channel further than this from BACKGROUND is "not background"
const DIFF_THRESHOLD = 8;          // a channel changed by more than this counts as a differing pixel
const MIN_NON_BG = 0.01;           // each shot: at least 1% of the pixels are not background
const MIN_DIFF_PIXELS = 50;        // the two shots: at least this many pixels differ
const CHROMIUM_FLAGS = ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
                        '--ignore-gpu-blocklist', '--disable-dev-shm-usage'];

class CheckError extends Error {}
const fail = (msg) => { throw new CheckError(msg); };

// --- tiny static server ---------------------------------------------------------------------------

const MIME = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript',
               '.json': 'application/json', '.bin': 'application/octet-stream', '.glb': 'model/gltf-binary',
               '.png': 'image/png', '.css': 'text/css' };

function serve(root) {
  const server = http.createServer((req, res) => {
    const rel = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const file = path.join(root, rel.endsWith('/') ? rel + 'index.html' : rel);
    if (!file.startsWith(root + path.sep) && file !== root) { res.writeHead(403).end(); return; }
    fs.readFile(file, (err, data) => {
      if (err) { res.writeHead(404, { 'Content-Type': 'text/plain' }).end('not found'); return; }
      res.writeHead(200, { 'Content-Type': MIME[path.extname(file).toLowerCase()] || 'application/octet-stream',
                           'Cache-Control': 'no-store' }).end(data);
    });
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve(server)));
}

// --- PNG decoding (8-bit, non-interlaced, no palette: what Chromium writes) -----------------------

function decodePng(buf) {
  if (buf.readUInt32BE(0) !== 0x89504e47) fail('screenshot is not a PNG');
  let pos = 8, width = 0, height = 0, depth = 0, type = 0, interlace = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos), tag = buf.toString('latin1', pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    pos += 12 + len;
    if (tag === 'IHDR') [width, height, depth, type, interlace] =
      [data.readUInt32BE(0), data.readUInt32BE(4), data[8], data[9], data[12]];
    else if (tag === 'IDAT') idat.push(data);
    else if (tag === 'IEND') break;
  }
  const channels = { 0: 1, 2: 3, 4: 2, 6: 4 }[type];
  if (depth !== 8 || interlace !== 0 || !channels) fail(`unsupported PNG (depth ${depth}, colour type ${type})`);
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels, rgb = new Uint8Array(width * height * 3);
  let prev = new Uint8Array(stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const cur = Uint8Array.from(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    for (let x = 0; x < stride; x++) {
      const a = x >= channels ? cur[x - channels] : 0, b = prev[x], c = x >= channels ? prev[x - channels] : 0;
      let p = 0;
      if (filter === 1) p = a;
      else if (filter === 2) p = b;
      else if (filter === 3) p = (a + b) >> 1;
      else if (filter === 4) {
        const pa = Math.abs(b - c), pb = Math.abs(a - c), pc = Math.abs(a + b - 2 * c);
        p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      cur[x] = (cur[x] + p) & 255;
    }
    for (let x = 0; x < width; x++)
      for (let k = 0; k < 3; k++) rgb[(y * width + x) * 3 + k] = cur[x * channels + (channels < 3 ? 0 : k)];
    prev = cur;
  }
  return { width, height, rgb };
}

// Pixels outside the UI overlay (`skip`, a rectangle in pixels), as indices into img.rgb / 3.
function sceneMask(img, skip) {
  const mask = new Uint8Array(img.width * img.height);
  for (let y = 0; y < img.height; y++)
    for (let x = 0; x < img.width; x++)
      mask[y * img.width + x] = skip && x >= skip.x0 && x < skip.x1 && y >= skip.y0 && y < skip.y1 ? 0 : 1;
  return mask;
}

function nonBackground(img, mask) {
  let n = 0, total = 0, varied = false;
  const p = img.rgb, first = mask.indexOf(1) * 3;
  for (let i = 0; i < mask.length; i++) {
    if (!mask[i]) continue;
    total++;
    const o = 3 * i;
    if (Math.max(...[0, 1, 2].map((k) => Math.abs(p[o + k] - BACKGROUND[k]))) > BG_TOLERANCE) n++;
    if (p[o] !== p[first] || p[o + 1] !== p[first + 1] || p[o + 2] !== p[first + 2]) varied = true;
  }
  return { fraction: n / Math.max(1, total), varied };
}

function differing(a, b, mask) {
  let n = 0;
  for (let i = 0; i < mask.length; i++) {
    const o = 3 * i;
    if (mask[i] && Math.max(Math.abs(a.rgb[o] - b.rgb[o]), Math.abs(a.rgb[o + 1] - b.rgb[o + 1]),
                            Math.abs(a.rgb[o + 2] - b.rgb[o + 2])) > DIFF_THRESHOLD) n++;
  }
  return n;
}

// The frame whose colours differ most from frame 0 (by frames.json and its chunks); the last frame if none do.
function frameOfGreatestChange(dir) {
  const info = JSON.parse(fs.readFileSync(path.join(dir, 'frames.json'), 'utf8'));
  const n = info.frameCount, stride = info.frameStride, offset = info.colors.offset;
  const files = info.chunks.map((c) => ({ ...c, bin: fs.readFileSync(path.join(dir, c.file)) }));
  const colours = (k) => {
    const c = files.find((x) => k >= x.first && k < x.first + x.count);
    return c.bin.subarray((k - c.first) * stride + offset);
  };
  const bytes = 3 * info.meshes.reduce((s, m) => Math.max(s, m.firstVertex + m.vertexCount), 0);
  const step = Math.max(1, Math.floor(bytes / 300000));
  const zero = colours(0);
  let best = n - 1, bestSum = 0;
  for (let k = 1; k < n; k++) {
    const at = colours(k);
    let sum = 0;
    for (let i = 0; i < bytes; i += step) sum += Math.abs(at[i] - zero[i]);
    if (sum > bestSum) { best = k; bestSum = sum; }
  }
  return best;
}

const require = createRequire(import.meta.url);   // CommonJS resolution: honours NODE_PATH
function load(name) {
  try { return require(name); } catch (e) {
    fail(`cannot load ${name} (run \`npm ci\` in ${path.dirname(new URL(import.meta.url).pathname)}` +
         ` or set NODE_PATH to a node_modules holding it): ${e.message}`);
  }
}

async function validateGlb(file) {
  const validator = load('gltf-validator');
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: 'scene.glb', maxIssues: 20, externalResourceFunction: (uri) => Promise.reject(new Error(`external ${uri}`)) });
  const errors = report.issues.messages.filter((m) => m.severity === 0);
  if (report.issues.numErrors > 0)
    fail(`scene.glb fails glTF validation (${report.issues.numErrors} errors):\n` +
         errors.map((m) => `  ${m.code} ${m.pointer || ''}: ${m.message}`).join('\n'));
  return report.issues.numWarnings;
}

// --- main -------------------------------------------------------------------------------------------

async function main() {
  const [dirArg, prefix] = process.argv.slice(2);
  if (!dirArg || !prefix) { console.error('usage: node view_check.mjs DIR OUTPNG_PREFIX'); return 1; }
  const dir = path.resolve(dirArg);
  if (!fs.existsSync(path.join(dir, 'index.html'))) fail(`${dir} has no index.html`);
  const exe = process.env.CHROMIUM || '/usr/bin/chromium';
  if (!fs.existsSync(exe)) { console.log(`view_check: SKIP: no Chromium at ${exe}`); return 77; }
  const pp = load('puppeteer-core'), puppeteer = pp.default || pp;
  // a missing or broken file is left to the page to report (the check wants the page to say so)
  const glb = path.join(dir, 'scene.glb');
  const glbWarnings = fs.existsSync(glb) ? await validateGlb(glb) : 'n/a';
  let frameB;
  try { frameB = frameOfGreatestChange(dir); } catch { frameB = -1; }
  const server = await serve(dir);
  const url = `http://127.0.0.1:${server.address().port}/index.html`;
  const log = [];
  const browser = await puppeteer.launch({ executablePath: exe, headless: true, args: CHROMIUM_FLAGS,
                                           defaultViewport: { width: 800, height: 600 } });
  try {
    const page = await browser.newPage();
    page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warn') log.push(`console.${m.type()}: ${m.text()}`); });
    page.on('pageerror', (e) => log.push(`page error: ${e.message}`));
    page.on('requestfailed', (r) => log.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
    page.on('response', (r) => { if (r.status() >= 400) log.push(`HTTP ${r.status()}: ${r.url()}`); });
    await page.goto(url, { waitUntil: 'load' });
    const result = await page.waitForFunction(() => !!window.mflm, { timeout: 60000 })
      .then(() => page.evaluate(() => Promise.race([
        window.mflm.ready.then(() => 'ok', (e) => 'error: ' + (e && e.message || e)),
        new Promise((r) => setTimeout(() => r('timed out after 60 s'), 60000))])))
      .catch((e) => `window.mflm never appeared (${e.message})`);
    if (result !== 'ok') fail(`page did not become ready: ${result}`);

    const state = await page.evaluate(() => {
      const r = document.getElementById('ui').getBoundingClientRect(), d = devicePixelRatio;
      return { frameCount: window.mflm.frameCount, filecam: document.getElementById('filecam').checked,
               hasCamera: !document.getElementById('filecam').disabled,
               ui: { x0: Math.floor(r.left * d), y0: Math.floor(r.top * d), x1: Math.ceil(r.right * d), y1: Math.ceil(r.bottom * d) } };
    });
    const n = state.frameCount;
    if (!Number.isInteger(n) || n < 1) fail(`window.mflm.frameCount is ${n}`);
    if (frameB < 0 || frameB >= n) frameB = n - 1;
    if (state.hasCamera && !state.filecam) fail('"file camera" is not checked at start');

    const shoot = async (k, suffix) => {
      await page.evaluate((k) => window.mflm.setFrame(k), k);
      const png = Buffer.from(await page.screenshot({ type: 'png' }));
      if (suffix) fs.writeFileSync(`${prefix}_${suffix}.png`, png);
      return decodePng(png);
    };
    const a = await shoot(0, 'a');
    const b = await shoot(n > 1 ? frameB : 0, 'b');
    const mask = sceneMask(a, state.ui);
    const na = nonBackground(a, mask), nb = nonBackground(b, mask);
    for (const [s, r] of [['a', na], ['b', nb]]) {
      if (r.fraction <= MIN_NON_BG) fail(`${prefix}_${s}.png is blank: ${(100 * r.fraction).toFixed(2)}% non-background`);
      if (!r.varied) fail(`${prefix}_${s}.png is a single colour`);
    }
    const diff = differing(a, b, mask);
    if (n > 1 && diff < MIN_DIFF_PIXELS)
      fail(`frames 0 and ${frameB} look the same: ${diff} pixels differ by more than ${DIFF_THRESHOLD}`);

    let played = 'n/a';
    if (n > 1) {
      const before = await page.$eval('#slider', (s) => s.value);
      await page.click('#play');
      played = await page.waitForFunction((v) => document.getElementById('slider').value !== v, { timeout: 2000 }, before)
        .then(() => page.$eval('#slider', (s) => s.value), () => null);
      await page.click('#play');
      if (played === null) fail('pressing play did not advance the frame slider within 2 s');
      played = `${before}->${played}`;
    }

    // with several frame files: the slider moved to a frame whose file is on its way, then back to a
    // frame whose file is held, stays there when the first file arrives (the last asked for wins)
    let scrub = 'n/a';
    const files = JSON.parse(fs.readFileSync(path.join(dir, 'frames.json'), 'utf8')).chunks || [];
    if (files.length > 1) {
      await page.evaluate(() => window.mflm.setFrame(0));
      const far = files[files.length - 1].first;
      await page.evaluate((far) => {
        const s = document.getElementById('slider');
        for (const v of [far, 1]) { s.value = String(v); s.dispatchEvent(new Event('input')); }
      }, far);
      await new Promise((r) => setTimeout(r, 1500));
      const at = await page.$eval('#slider', (s) => s.value);
      if (at !== '1') fail(`the slider moved to frame ${far} and back to 1 shows frame ${at} once the files arrive`);
      scrub = `${far}->1 held`;
    }

    const walkFrom = await shoot(Number(await page.$eval('#slider', (s) => s.value)), null);
    await page.keyboard.down('KeyD');           // sideways: changes an orthographic view too
    await new Promise((r) => setTimeout(r, 400));
    await page.keyboard.up('KeyD');
    const walkTo = await shoot(Number(await page.$eval('#slider', (s) => s.value)), null);
    const walked = differing(walkFrom, walkTo, mask);
    if (walked < MIN_DIFF_PIXELS) fail(`walking sideways (D) did not change the view (${walked} pixels differ)`);
    if (await page.$eval('#filecam', (c) => c.checked)) fail('walking (D) did not uncheck "file camera"');

    // net::ERR_ABORTED shows up now and then for scene.glb (which GLTFLoader reads as a stream) although it
    // loaded: not an error by itself; a file that really failed makes `ready` reject or logs an HTTP status.
    const errors = log.filter((l) => !l.startsWith('console.warn') && !/^request failed: .* net::ERR_ABORTED$/.test(l));
    if (errors.length) fail(`page reported errors:\n  ${errors.join('\n  ')}`);
    console.log(`view_check: OK: ${n} frames, shots of frames 0 and ${frameB}: non-background ` +
                `${(100 * na.fraction).toFixed(1)}% / ${(100 * nb.fraction).toFixed(1)}%, ${diff} pixels differ ` +
                `(of ${mask.reduce((s, v) => s + v, 0)}); play ${played}; scrub ${scrub}; walk changed ${walked} pixels; ` +
                `scene.glb valid (${glbWarnings} warnings)`);
    return 0;
  } catch (e) {
    if (log.length) console.error(`view_check: page log:\n  ${log.join('\n  ')}`);
    throw e;
  } finally {
    await browser.close().catch(() => {});
    server.close();
  }
}

const watchdog = setTimeout(() => { console.error('view_check: FAIL: timed out after 240 s'); process.exit(1); }, 240000);
main().then((code) => { clearTimeout(watchdog); process.exit(code); }, (e) => {
  console.error(`view_check: FAIL: ${e instanceof CheckError ? e.message : e.stack || e}`);
  process.exit(1);
});
