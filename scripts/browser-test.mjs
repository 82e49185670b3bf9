// Headless-browser test of a kinodyn viewer page; run by scripts/browser-test.sh.
//   node browser-test.mjs VIEWER.html TRAJECTORY_CSV OUTDIR
// Exit status: 0 pass, 1 a check failed, 2 setup error.
import { createRequire } from 'node:module';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [htmlPath, csvPath, outDir] = process.argv.slice(2);
if (!outDir) { console.error('usage: node browser-test.mjs VIEWER.html TRAJECTORY_CSV OUTDIR'); process.exit(2); }
const modules = process.env.BROWSER_TEST_NODE_MODULES;
if (!modules) { console.error('browser-test: BROWSER_TEST_NODE_MODULES is not set'); process.exit(2); }
const require = createRequire(path.join(path.resolve(modules), 'noop.js'));
const { chromium } = require('playwright-core');

const TOL = 1e-6;
let failures = 0;
const fail = (msg) => { failures++; console.error('FAIL: ' + msg); };
const ok = (msg) => console.log('ok: ' + msg);

// ---- the trajectory CSV: t and the q<i> columns ----
function readTrajectory(file) {
  const lines = readFileSync(file, 'utf8').split(/\r?\n/).filter((l) => l.trim() !== '' && !l.startsWith('#'));
  const header = lines[0].split(',').map((c) => c.trim());
  const tCol = header.findIndex((c) => /^t(\s|$)/.test(c));
  if (tCol < 0) throw new Error(`${file}: no t column`);
  const qCols = [];
  header.forEach((c, k) => { const m = /^q(\d+)(\s|$)/.exec(c); if (m) qCols[Number(m[1]) - 1] = k; });
  if (qCols.length === 0 || qCols.some((k) => k === undefined)) throw new Error(`${file}: q1..qn columns missing`);
  const rows = lines.slice(1).map((l, n) => {
    const cells = l.split(',').map(Number);
    if (cells.length !== header.length || cells.some((v) => !Number.isFinite(v))) throw new Error(`${file}: bad row ${n + 2}`);
    return cells;
  });
  return { t: rows.map((r) => r[tCol]), q: rows.map((r) => qCols.map((k) => r[k])) };
}
function interpolate(traj, t) {
  const T = traj.t, n = T.length;
  if (t <= T[0]) return traj.q[0];
  if (t >= T[n - 1]) return traj.q[n - 1];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (T[m] <= t) lo = m; else hi = m; }
  const a = (t - T[lo]) / (T[hi] - T[lo]);
  return traj.q[lo].map((v, j) => v + a * (traj.q[hi][j] - v));
}

// ---- in the page ----
async function pixelStats(page) {
  return page.evaluate(() => {
    const gl = document.getElementById('gl');
    const c = document.createElement('canvas'); c.width = gl.width; c.height = gl.height;
    const g = c.getContext('2d'); g.drawImage(gl, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const bg = [d[0], d[1], d[2]];
    let fg = 0; const colours = new Set();
    for (let i = 0; i < d.length; i += 4) {
      const diff = Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]);
      if (diff > 40) { fg++; colours.add((d[i] >> 5) + ',' + (d[i + 1] >> 5) + ',' + (d[i + 2] >> 5)); }
    }
    return { width: c.width, height: c.height, background: bg, foreground: fg, colours: colours.size };
  });
}
const jointValues = (page) => page.$$eval('[id^="joint-value-"]', (cells) => cells.map((c) => Number(c.dataset.si)));
const shownTime = (page) => page.$eval('#time', (e) => Number(e.dataset.si));

async function main() {
  const traj = readTrajectory(csvPath);
  const url = pathToFileURL(path.resolve(htmlPath)).href;
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    timeout: 30000,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--window-size=1000,700'],
  });
  try {
    const context = await browser.newContext({ viewport: { width: 1000, height: 700 } });
    // No network: any request other than the page itself fails the test.
    const requests = [];
    await context.route('**/*', (route) => {
      const u = route.request().url();
      if (u.startsWith(url.split('?')[0])) return route.continue();
      requests.push(u); return route.abort();
    });
    const page = await context.newPage();
    page.setDefaultTimeout(20000);
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });

    // 1. frozen at t = 0: renders, WebGL2 works, the canvas is not empty
    await page.goto(url + '?t=0');
    await page.waitForSelector('body[data-ready="1"]');
    await page.waitForTimeout(500); // resize checks and a few frames
    const webgl = await page.$eval('body', (b) => b.dataset.webgl);
    if (webgl !== 'ok') fail(`WebGL2 is not available in the page (data-webgl=${webgl})`);
    else ok('WebGL2 context');
    const px = await pixelStats(page);
    if (px.height < 400) fail(`3D canvas is only ${px.width}x${px.height} px`);
    if (px.foreground < 300 || px.colours < 4) fail(`3D canvas looks empty: ${px.foreground} non-background pixels in ${px.colours} colours`);
    else ok(`3D canvas ${px.width}x${px.height}: ${px.foreground} non-background pixels in ${px.colours} colours`);
    const tStart = await shownTime(page);
    const q0 = await jointValues(page);
    if (q0.length !== traj.q[0].length) fail(`page shows ${q0.length} joints, the CSV has ${traj.q[0].length}`);
    await page.screenshot({ path: path.join(outDir, 'viewer-t0.png') });
    const frozenLater = await page.waitForTimeout(300).then(() => shownTime(page));
    if (frozenLater !== tStart) fail(`?t=0 did not freeze the animation (t went ${tStart} -> ${frozenLater})`);
    else ok(`?t=0 freezes the animation at t = ${tStart}`);

    // 2. move the slider: the joint values shown follow the CSV. First to a
    // time between frames (37 % of the motion), then to the frame nearest 61 %.
    // Between frames the page interpolates its own frames linearly, so that
    // check is strict only when the page's frame times are the CSV's rows
    // (a page with decimated frames is checked strictly at frame times only).
    const range = await page.$eval('#slider', (s) => [Number(s.min), Number(s.max)]);
    const frames = await page.$eval('#scene-data', (e) => JSON.parse(e.textContent).times);
    const sameTimes = frames.length === traj.t.length && frames.every((t, i) => Math.abs(t - traj.t[i]) <= 1e-12);
    const mid = range[0] + 0.61 * (range[1] - range[0]);
    const nearest = frames.reduce((b, t) => (Math.abs(t - mid) < Math.abs(b - mid) ? t : b), frames[0]);
    const targets = [[range[0] + 0.37 * (range[1] - range[0]), sameTimes], [nearest, true]];
    let q = q0;
    for (const [target, strict] of targets) {
      await page.$eval('#slider', (s, v) => { s.value = String(v); s.dispatchEvent(new Event('input', { bubbles: true })); }, target);
      await page.waitForTimeout(200);
      const t = await shownTime(page);
      if (Math.abs(t - target) > 1e-9 * Math.max(1, Math.abs(target))) fail(`slider set to ${target} but the page shows t = ${t}`);
      const prev = q;
      q = await jointValues(page);
      const want = interpolate(traj, t);
      if (!q.some((v, j) => Math.abs(v - prev[j]) > TOL)) fail(`joint values did not change when the slider moved to t = ${t}`);
      const worst = Math.max(...q.map((v, j) => Math.abs(v - want[j])));
      if (!strict) {
        console.log(`info: slider to t = ${t} (between frames of a page whose frames are not the CSV rows): max |diff| ${worst.toExponential(2)}, not checked`);
        continue;
      }
      q.forEach((v, j) => {
        const e = Math.abs(v - want[j]);
        if (!(e <= TOL)) fail(`joint ${j + 1} at t = ${t}: page ${v}, CSV ${want[j]} (|diff| ${e})`);
      });
      if (worst <= TOL) ok(`slider to t = ${t}: ${q.length} joint values match the CSV (max |diff| ${worst.toExponential(2)})`);
      if (target === targets[0][0]) await page.screenshot({ path: path.join(outDir, 'viewer-mid.png') });
    }
    if (!sameTimes) await page.screenshot({ path: path.join(outDir, 'viewer-mid.png') });
    const text = await page.$eval('#joint-value-0', (e) => e.textContent);
    if (!/(mm|\u00b0)/.test(text)) fail(`joint value cell shows "${text}" without mm or deg`);
    const px2 = await pixelStats(page);
    if (px2.foreground < 300) fail(`3D canvas empty after the slider moved (${px2.foreground} pixels)`);

    // orbit by dragging the 3D view: the picture changes
    const before = await page.$eval('#gl', (c) => c.toDataURL());
    const box = await page.$eval('#gl', (c) => { const r = c.getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; });
    await page.mouse.move(box[0], box[1]); await page.mouse.down();
    await page.mouse.move(box[0] + 80, box[1] + 20, { steps: 5 }); await page.mouse.up();
    await page.waitForTimeout(100);
    const after = await page.$eval('#gl', (c) => c.toDataURL());
    if (before === after) fail('dragging the 3D view did not change it'); else ok('drag orbits the view');

    // 3. without ?t the motion plays
    await page.goto(url);
    await page.waitForSelector('body[data-ready="1"]');
    const a = await shownTime(page);
    await page.waitForTimeout(400);
    const b = await shownTime(page);
    if (!(b !== a)) fail(`the animation does not play (t stays ${a})`);
    else ok(`plays: t ${a.toFixed(3)} -> ${b.toFixed(3)} s`);

    if (requests.length) fail('the page made network requests: ' + requests.join(', '));
    if (errors.length) fail('errors in the page: ' + errors.join(' | '));
  } finally {
    await browser.close();
  }

  // 4. without WebGL the page says so instead of showing a blank canvas
  const noGl = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    timeout: 30000,
    args: ['--no-sandbox', '--disable-gpu', '--disable-3d-apis', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = await noGl.newPage({ viewport: { width: 1000, height: 700 } });
    page.setDefaultTimeout(20000);
    await page.goto(pathToFileURL(path.resolve(htmlPath)).href + '?t=0');
    await page.waitForSelector('body[data-ready="1"]');
    const state = await page.$eval('body', (b) => b.dataset.webgl);
    const msg = await page.$eval('#glmsg', (m) => (m.hidden ? '' : m.textContent));
    if (state !== 'unavailable' || !/WebGL2 is not available/.test(msg)) fail(`without WebGL the page shows no message (data-webgl=${state})`);
    else ok('without WebGL the page shows a message');
  } finally {
    await noGl.close();
  }
}

// 5. (optional, XSS_PAGE=page.html) a page whose model name and link names
// are `<script>alert(1)</script>` shows that text and runs no script of it
async function xssCheck(xssPath) {
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    timeout: 30000,
    args: ['--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
    page.setDefaultTimeout(20000);
    const dialogs = [];
    page.on('dialog', (d) => { dialogs.push(d.message()); d.dismiss().catch(() => {}); });
    await page.goto(pathToFileURL(path.resolve(xssPath)).href + '?t=0');
    await page.waitForSelector('body[data-ready="1"]');
    await page.waitForTimeout(300);
    const title = await page.$eval('#title', (e) => e.textContent);
    const injected = await page.$$eval('script', (xs) => xs.filter((x) => /alert\(1\)/.test(x.textContent) && x.type !== 'application/json').length);
    if (dialogs.length) fail(`the page ran a script from a name: dialog "${dialogs.join(', ')}"`);
    else if (!title.includes('<script>alert(1)</script>')) fail(`the page does not show the model's name as text (title "${title}")`);
    else if (injected) fail(`a <script> element with the name's code exists in the page (${injected})`);
    else ok('a model named <script>alert(1)</script> is shown as text and runs no script');
  } finally {
    await browser.close();
  }
}

main().then(async () => {
  if (process.env.XSS_PAGE) await xssCheck(process.env.XSS_PAGE);
}).then(() => {
  if (failures) { console.error(`browser-test: FAILED (${failures} check(s))`); process.exit(1); }
  console.log(`browser-test: passed; screenshots in ${outDir}`);
}, (e) => { console.error('browser-test: FAILED: ' + (e && e.stack || e)); process.exit(1); });
