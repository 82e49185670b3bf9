// kinodyn viewer: WebGL2 robot view, time slider, joint table and plots.
// Written for kinodyn; no library. The scene comes from the JSON block
// #scene-data; every name reaches the DOM through textContent only.
'use strict';
(function () {
  const S = JSON.parse(document.getElementById('scene-data').textContent);
  const nF = S.times.length, nJ = S.joints.length, nL = S.links.length;
  const t0 = S.times[0], t1 = S.times[nF - 1];
  const $ = (id) => document.getElementById(id);
  const el = (tag, text) => { const e = document.createElement(tag); if (text !== undefined) e.textContent = text; return e; };

  $('title').textContent = S.title;

  // ---------- state ----------
  const params = new URLSearchParams(location.search);
  const frozen = params.has('t') && isFinite(parseFloat(params.get('t')));
  let time = frozen ? parseFloat(params.get('t')) : t0;
  let playing = !frozen && nF > 1;
  let speed = 1;
  let showFrames = false;
  const cur = { q: new Float64Array(nJ), links: new Float32Array(nL * 12), tool: new Float32Array(12) };

  // ---------- interpolation between frames ----------
  function frameAt(t) {
    if (t <= t0 || nF === 1) return [0, 0];
    if (t >= t1) return [nF - 1, 0];
    let lo = 0, hi = nF - 1;
    while (hi - lo > 1) { const m = (lo + hi) >> 1; if (S.times[m] <= t) lo = m; else hi = m; }
    return [lo, (t - S.times[lo]) / (S.times[lo + 1] - S.times[lo])];
  }
  function lerpInto(out, src, stride, i, a) {
    const b0 = i * stride;
    if (a === 0) { for (let k = 0; k < stride; k++) out[k] = src[b0 + k]; return; }
    const b1 = b0 + stride;
    for (let k = 0; k < stride; k++) out[k] = src[b0 + k] + a * (src[b1 + k] - src[b0 + k]);
  }
  function orthonormalize(m, o) {
    // Gram-Schmidt on the columns of the 3x3 part of a row-major 3x4 at offset o
    let x = [m[o], m[o + 4], m[o + 8]], y = [m[o + 1], m[o + 5], m[o + 9]];
    const nx = Math.hypot(x[0], x[1], x[2]) || 1; x = x.map((v) => v / nx);
    const d = x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; y = [y[0] - d * x[0], y[1] - d * x[1], y[2] - d * x[2]];
    const ny = Math.hypot(y[0], y[1], y[2]) || 1; y = y.map((v) => v / ny);
    const z = [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]];
    for (let r = 0; r < 3; r++) { m[o + 4 * r] = x[r]; m[o + 4 * r + 1] = y[r]; m[o + 4 * r + 2] = z[r]; }
  }

  // ---------- tables ----------
  function fmtJoint(v, unit) {
    if (unit === 'm') return (v * 1000).toFixed(3) + ' mm';
    if (unit === 'rad') return (v * 180 / Math.PI).toFixed(3) + '\u00b0';
    return v.toPrecision(6) + ' ' + unit;
  }
  const jointCells = [];
  S.joints.forEach((j, i) => {
    const tr = el('tr');
    tr.appendChild(el('td', 'q' + (i + 1)));
    tr.appendChild(el('td', j.name));
    const td = el('td'); td.className = 'v'; td.id = 'joint-value-' + i;
    tr.appendChild(td); $('joints').appendChild(tr); jointCells.push(td);
  });
  const toolCells = {};
  [['x', 'mm'], ['y', 'mm'], ['z', 'mm'], ['roll', 'deg'], ['pitch', 'deg'], ['yaw', 'deg']].forEach(([k, u]) => {
    const tr = el('tr'); tr.appendChild(el('td', k));
    const td = el('td'); td.className = 'v'; td.id = 'tool-' + k;
    tr.appendChild(td); tr.appendChild(el('td', u)); $('tool').appendChild(tr); toolCells[k] = td;
  });

  // ---------- slider and controls ----------
  const slider = $('slider');
  slider.min = String(t0); slider.max = String(t1); slider.value = String(time);
  const playBtn = $('play');
  function syncPlay() { playBtn.textContent = playing ? 'Pause' : 'Play'; }
  playBtn.addEventListener('click', () => {
    playing = !playing && nF > 1;
    if (playing && time >= t1) time = t0;
    lastNow = null; syncPlay();
  });
  $('speed').addEventListener('change', (e) => { speed = parseFloat(e.target.value) || 1; });
  slider.addEventListener('input', () => { playing = false; syncPlay(); update(parseFloat(slider.value)); });
  $('frames').addEventListener('change', (e) => { showFrames = e.target.checked; draw(); });
  syncPlay();

  // ---------- plots ----------
  const plots = S.plots.map((p) => {
    const box = el('div'); box.className = 'plot';
    const head = el('div'); const pt = el('span', p.title + ' [' + p.unit + ']'); pt.className = 'ptitle';
    head.appendChild(pt);
    if (p.second) head.appendChild(el('span', '  (dashed: ' + p.second.label + ')'));
    box.appendChild(head);
    const cv = el('canvas'); box.appendChild(cv); $('plots').appendChild(box);
    return { p, cv, base: null, w: 0, h: 0 };
  });
  function plotRange(p) {
    let lo = Infinity, hi = -Infinity;
    const scan = (vs) => vs.forEach((v) => { if (v !== null && isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } });
    scan(p.values); if (p.second) scan(p.second.values);
    if (!isFinite(lo)) { lo = -1; hi = 1; }
    if (hi - lo < 1e-12 * Math.max(1, Math.abs(hi))) { const d = Math.abs(hi) > 0 ? Math.abs(hi) * 0.05 : 1; lo -= d; hi += d; }
    const pad = (hi - lo) * 0.06; return [lo - pad, hi + pad];
  }
  const PL = 46, PR = 8, PT = 6, PB = 18;
  function drawPlotBase(P) {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(50, P.cv.clientWidth), h = Math.max(40, P.cv.clientHeight);
    P.cv.width = Math.round(w * dpr); P.cv.height = Math.round(h * dpr); P.w = w; P.h = h;
    const base = document.createElement('canvas'); base.width = P.cv.width; base.height = P.cv.height;
    const g = base.getContext('2d'); g.scale(dpr, dpr);
    const [lo, hi] = plotRange(P.p); P.lo = lo; P.hi = hi;
    const X = (t) => PL + (nF > 1 ? (t - t0) / (t1 - t0) : 0.5) * (w - PL - PR);
    const Y = (v) => PT + (hi - v) / (hi - lo) * (h - PT - PB);
    g.fillStyle = '#fff'; g.fillRect(0, 0, w, h);
    g.strokeStyle = '#ddd'; g.fillStyle = '#555'; g.font = '10px sans-serif'; g.lineWidth = 1;
    for (let k = 0; k <= 4; k++) {
      const v = lo + (hi - lo) * k / 4, y = Y(v);
      g.beginPath(); g.moveTo(PL, y); g.lineTo(w - PR, y); g.stroke();
      g.textAlign = 'right'; g.textBaseline = k === 0 ? 'bottom' : k === 4 ? 'top' : 'middle'; g.fillText(Number(v.toPrecision(3)).toString(), PL - 3, y);
    }
    g.textAlign = 'center'; g.textBaseline = 'top';
    for (let k = 0; k <= 4; k++) { const t = t0 + (t1 - t0) * k / 4; g.fillText(Number(t.toPrecision(3)) + ' s', X(t), h - PB + 3); }
    const line = (vs, color, dash, width) => {
      g.strokeStyle = color; g.lineWidth = width; g.setLineDash(dash); g.beginPath();
      let pen = false;
      const step = Math.max(1, Math.floor(nF / (4 * w)));
      for (let i = 0; i < nF; i += step) {
        const v = vs[i];
        if (v === null || !isFinite(v)) { pen = false; continue; }
        if (pen) g.lineTo(X(S.times[i]), Y(v)); else { g.moveTo(X(S.times[i]), Y(v)); pen = true; }
      }
      g.stroke(); g.setLineDash([]);
    };
    line(P.p.values, '#0072B2', [], 2);
    if (P.p.second) line(P.p.second.values, '#E69F00', [5, 4], 1.5);
    P.base = base; P.X = X;
  }
  function drawPlot(P) {
    if (!P.base || P.w !== Math.max(50, P.cv.clientWidth) || P.h !== Math.max(40, P.cv.clientHeight)) drawPlotBase(P);
    const g = P.cv.getContext('2d'); const dpr = window.devicePixelRatio || 1;
    g.setTransform(1, 0, 0, 1, 0, 0); g.drawImage(P.base, 0, 0); g.scale(dpr, dpr);
    const x = P.X(Math.min(t1, Math.max(t0, time)));
    g.strokeStyle = '#D55E00'; g.lineWidth = 1.5; g.beginPath(); g.moveTo(x, PT); g.lineTo(x, P.h - PB); g.stroke();
  }

  // ---------- the one update function (slider, ?t and playback) ----------
  function update(t) {
    if (!isFinite(t)) return;
    time = Math.min(t1, Math.max(t0, t));
    const [i, a] = frameAt(time);
    lerpInto(cur.q, S.jointValues, nJ, i, a);
    lerpInto(cur.links, S.linkPoses, nL * 12, i, a);
    lerpInto(cur.tool, S.toolPoses, 12, i, a);
    if (a !== 0) { for (let l = 0; l < nL; l++) orthonormalize(cur.links, 12 * l); orthonormalize(cur.tool, 0); }
    if (document.activeElement !== slider || playing) slider.value = String(time);
    $('time').textContent = 't = ' + time.toFixed(3) + ' s';
    $('time').dataset.si = String(time);
    for (let j = 0; j < nJ; j++) { jointCells[j].textContent = fmtJoint(cur.q[j], S.joints[j].unit); jointCells[j].dataset.si = String(cur.q[j]); }
    const T = cur.tool;
    const rpy = [Math.atan2(T[9], T[10]), Math.atan2(-T[8], Math.hypot(T[9], T[10])), Math.atan2(T[4], T[0])];
    [['x', T[3] * 1000], ['y', T[7] * 1000], ['z', T[11] * 1000]].forEach(([k, v]) => { toolCells[k].textContent = v.toFixed(2); });
    ['roll', 'pitch', 'yaw'].forEach((k, n) => { toolCells[k].textContent = (rpy[n] * 180 / Math.PI).toFixed(2); });
    plots.forEach(drawPlot);
    draw();
  }

  // ---------- WebGL2 ----------
  const canvas = $('gl');
  const gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: true });
  let draw = () => {};
  let sceneSize = 1;
  const cam = { yaw: -0.9, pitch: 0.45, dist: 3, target: [0, 0, 0.3] };

  function boundsOf() {
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    const add = (x, y, z) => { const p = [x, y, z]; for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); } };
    const B = S.basePose; add(B[3], B[7], B[11]);
    for (let f = 0; f < nF; f += Math.max(1, Math.floor(nF / 50))) {
      for (let l = 0; l < nL; l++) { const o = (f * nL + l) * 12; add(S.linkPoses[o + 3], S.linkPoses[o + 7], S.linkPoses[o + 11]); }
      const o = f * 12; add(S.toolPoses[o + 3], S.toolPoses[o + 7], S.toolPoses[o + 11]);
    }
    S.meshes.forEach((m) => {
      const P = S.linkPoses, o = m.link * 12;
      for (let v = 0; v < m.positions.length; v += 3) {
        const x = m.positions[v], y = m.positions[v + 1], z = m.positions[v + 2];
        add(P[o] * x + P[o + 1] * y + P[o + 2] * z + P[o + 3], P[o + 4] * x + P[o + 5] * y + P[o + 6] * z + P[o + 7], P[o + 8] * x + P[o + 9] * y + P[o + 10] * z + P[o + 11]);
      }
    });
    return [lo, hi];
  }

  if (!gl) {
    const msg = $('glmsg');
    msg.textContent = 'WebGL2 is not available in this browser, so the 3D view cannot be shown. ' +
      'The time slider, the joint and tool tables and the plots still work. ' +
      'Try a current Firefox, Chrome or Safari with hardware acceleration (or WebGL) enabled.';
    msg.hidden = false;
    $('hint').hidden = true;
    document.body.dataset.webgl = 'unavailable';
  } else {
    document.body.dataset.webgl = 'ok';
    const compile = (type, src) => {
      const s = gl.createShader(type); gl.shaderSource(s, src); gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      return s;
    };
    const program = (vs, fs) => {
      const p = gl.createProgram();
      gl.attachShader(p, compile(gl.VERTEX_SHADER, vs)); gl.attachShader(p, compile(gl.FRAGMENT_SHADER, fs));
      gl.bindAttribLocation(p, 0, 'aPos'); gl.bindAttribLocation(p, 1, 'aAux');
      gl.linkProgram(p);
      if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
      return p;
    };
    const meshProg = program(
      '#version 300 es\nlayout(location=0) in vec3 aPos; layout(location=1) in vec3 aAux;\n' +
      'uniform mat4 uVP, uM; out vec3 vN;\n' +
      'void main() { vN = mat3(uM) * aAux; gl_Position = uVP * uM * vec4(aPos, 1.0); }',
      '#version 300 es\nprecision highp float; in vec3 vN; uniform vec3 uColor; out vec4 o;\n' +
      'void main() { vec3 n = normalize(vN); vec3 l = normalize(vec3(0.45, 0.3, 0.85));\n' +
      ' float d = max(dot(n, l), 0.0) + 0.25 * max(dot(n, -l), 0.0);\n' +
      ' o = vec4(uColor * (0.32 + 0.68 * d), 1.0); }');
    const lineProg = program(
      '#version 300 es\nlayout(location=0) in vec3 aPos; layout(location=1) in vec3 aAux;\n' +
      'uniform mat4 uVP, uM; out vec3 vC;\n' +
      'void main() { vC = aAux; gl_Position = uVP * uM * vec4(aPos, 1.0); }',
      '#version 300 es\nprecision highp float; in vec3 vC; out vec4 o; void main() { o = vec4(vC, 1.0); }');
    const U = (p, n) => gl.getUniformLocation(p, n);
    const mU = { vp: U(meshProg, 'uVP'), m: U(meshProg, 'uM'), color: U(meshProg, 'uColor') };
    const lU = { vp: U(lineProg, 'uVP'), m: U(lineProg, 'uM') };

    const makeVao = (interleaved) => {
      const vao = gl.createVertexArray(); gl.bindVertexArray(vao);
      const buf = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, buf);
      gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(interleaved), gl.STATIC_DRAW);
      gl.enableVertexAttribArray(0); gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 24, 0);
      gl.enableVertexAttribArray(1); gl.vertexAttribPointer(1, 3, gl.FLOAT, false, 24, 12);
      gl.bindVertexArray(null);
      return { vao, count: interleaved.length / 6 };
    };
    // meshes: one vertex per triangle corner with the face normal (flat shading)
    const meshes = S.meshes.map((m) => {
      const P = m.positions, data = [];
      const T = m.triangles; // flat: 3 vertex indices per triangle
      for (let t = 0; t + 2 < T.length; t += 3) {
        const a = [T[t], T[t + 1], T[t + 2]].map((i) => [P[3 * i], P[3 * i + 1], P[3 * i + 2]]);
        const u = [a[1][0] - a[0][0], a[1][1] - a[0][1], a[1][2] - a[0][2]];
        const v = [a[2][0] - a[0][0], a[2][1] - a[0][1], a[2][2] - a[0][2]];
        let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        const len = Math.hypot(n[0], n[1], n[2]) || 1; n = n.map((c) => c / len);
        a.forEach((p) => data.push(p[0], p[1], p[2], n[0], n[1], n[2]));
      }
      return { link: m.link, color: m.color, ...makeVao(data) };
    });
    // display frame: the world rotated so that its up direction is +z
    const UP = (() => { const u = S.up || [0, 0, 1]; const l = Math.hypot(u[0], u[1], u[2]); return l > 0 ? [u[0] / l, u[1] / l, u[2] / l] : [0, 0, 1]; })();
    const Wr = (() => { // rows of the rotation taking UP to +z (Rodrigues)
      const z = [0, 0, 1], c = UP[2];
      const a = [UP[1] * z[2] - UP[2] * z[1], UP[2] * z[0] - UP[0] * z[2], UP[0] * z[1] - UP[1] * z[0]];
      const s = Math.hypot(a[0], a[1], a[2]);
      if (s < 1e-12) return c > 0 ? [[1, 0, 0], [0, 1, 0], [0, 0, 1]] : [[1, 0, 0], [0, -1, 0], [0, 0, -1]];
      const k = a.map((x) => x / s), K = [[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]];
      const R = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
      for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) {
        let kk = 0; for (let m = 0; m < 3; m++) kk += K[i][m] * K[m][j];
        R[i][j] += s * K[i][j] + (1 - c) * kk;
      }
      return R;
    })();
    const W = new Float32Array([Wr[0][0], Wr[1][0], Wr[2][0], 0, Wr[0][1], Wr[1][1], Wr[2][1], 0, Wr[0][2], Wr[1][2], Wr[2][2], 0, 0, 0, 0, 1]);
    const Winv = new Float32Array([Wr[0][0], Wr[0][1], Wr[0][2], 0, Wr[1][0], Wr[1][1], Wr[1][2], 0, Wr[2][0], Wr[2][1], Wr[2][2], 0, 0, 0, 0, 1]);
    const toDisplay = (p) => [0, 1, 2].map((i) => Wr[i][0] * p[0] + Wr[i][1] * p[1] + Wr[i][2] * p[2]);
    const [lo, hi] = boundsOf();
    const ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]].map((e) => (isFinite(e) ? e : 0));
    sceneSize = Math.max(0.2, Math.hypot(ext[0], ext[1], ext[2]));
    cam.target = toDisplay([0, 1, 2].map((k) => (isFinite(lo[k]) ? (lo[k] + hi[k]) / 2 : 0)));
    cam.dist = sceneSize * 1.9;
    // ground grid in z = 0 around the scene
    const niceStep = (x) => { const p = Math.pow(10, Math.floor(Math.log10(x))); const r = x / p; return (r < 2 ? 1 : r < 5 ? 2 : 5) * p; };
    const step = niceStep(sceneSize / 8), half = Math.ceil(sceneSize / step) * step;
    const gx = Math.round(cam.target[0] / step) * step, gy = Math.round(cam.target[1] / step) * step;
    const gridData = [];
    for (let k = -half; k <= half + 1e-9; k += step) {
      const c = Math.abs(k) < 1e-9 ? [0.55, 0.58, 0.62] : [0.75, 0.78, 0.8];
      gridData.push(gx + k, gy - half, 0, ...c, gx + k, gy + half, 0, ...c);
      gridData.push(gx - half, gy + k, 0, ...c, gx + half, gy + k, 0, ...c);
    }
    const grid = makeVao(gridData);
    const axesOf = (L) => makeVao([0, 0, 0, 0.9, 0.1, 0.1, L, 0, 0, 0.9, 0.1, 0.1, 0, 0, 0, 0.1, 0.7, 0.1, 0, L, 0, 0.1, 0.7, 0.1, 0, 0, 0, 0.1, 0.2, 0.95, 0, 0, L, 0.1, 0.2, 0.95]);
    const bigAxes = axesOf(sceneSize * 0.18), smallAxes = axesOf(sceneSize * 0.09);

    const mat4FromPose = (P, o) => new Float32Array([P[o], P[o + 4], P[o + 8], 0, P[o + 1], P[o + 5], P[o + 9], 0, P[o + 2], P[o + 6], P[o + 10], 0, P[o + 3], P[o + 7], P[o + 11], 1]);
    const IDENT = new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    const mul = (a, b) => { const r = new Float32Array(16); for (let c = 0; c < 4; c++) for (let rr = 0; rr < 4; rr++) { let s = 0; for (let k = 0; k < 4; k++) s += a[k * 4 + rr] * b[c * 4 + k]; r[c * 4 + rr] = s; } return r; };
    const eyeOf = () => { const cp = Math.cos(cam.pitch); return [cam.target[0] + cam.dist * cp * Math.cos(cam.yaw), cam.target[1] + cam.dist * cp * Math.sin(cam.yaw), cam.target[2] + cam.dist * Math.sin(cam.pitch)]; };
    const norm = (v) => { const l = Math.hypot(v[0], v[1], v[2]) || 1; return [v[0] / l, v[1] / l, v[2] / l]; };
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    function viewBasis() {
      const e = eyeOf(), f = norm([cam.target[0] - e[0], cam.target[1] - e[1], cam.target[2] - e[2]]);
      const s = norm(cross(f, [0, 0, 1])), u = cross(s, f);
      return { e, f, s, u };
    }
    function viewProj(aspect) {
      const { e, f, s, u } = viewBasis();
      const V = new Float32Array([s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, -dot(s, e), -dot(u, e), dot(f, e), 1]);
      const near = cam.dist * 0.01, far = cam.dist * 20 + sceneSize * 4, fy = 1 / Math.tan(Math.PI / 8);
      const Pm = new Float32Array([fy / aspect, 0, 0, 0, 0, fy, 0, 0, 0, 0, (far + near) / (near - far), -1, 0, 0, 2 * far * near / (near - far), 0]);
      return mul(mul(Pm, V), W);
    }

    draw = function () {
      const w = canvas.width, h = canvas.height;
      gl.viewport(0, 0, w, h);
      gl.clearColor(0.91, 0.925, 0.937, 1); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.enable(gl.DEPTH_TEST);
      const VP = viewProj(w / Math.max(1, h));
      gl.useProgram(lineProg); gl.uniformMatrix4fv(lU.vp, false, VP);
      const lines = (obj, M) => { gl.uniformMatrix4fv(lU.m, false, M); gl.bindVertexArray(obj.vao); gl.drawArrays(gl.LINES, 0, obj.count); };
      lines(grid, Winv); // the grid is laid out in the display frame
      gl.useProgram(meshProg); gl.uniformMatrix4fv(mU.vp, false, VP);
      meshes.forEach((m) => {
        gl.uniformMatrix4fv(mU.m, false, mat4FromPose(cur.links, 12 * m.link));
        gl.uniform3f(mU.color, m.color[0], m.color[1], m.color[2]);
        gl.bindVertexArray(m.vao); gl.drawArrays(gl.TRIANGLES, 0, m.count);
      });
      // frames on top of the meshes, so a frame inside a link stays visible
      gl.disable(gl.DEPTH_TEST);
      gl.useProgram(lineProg);
      lines(bigAxes, mat4FromPose(S.basePose, 0));
      lines(bigAxes, mat4FromPose(cur.tool, 0));
      if (showFrames) for (let l = 0; l < nL; l++) lines(smallAxes, mat4FromPose(cur.links, 12 * l));
      gl.bindVertexArray(null);
    };

    // orbit / pan / zoom
    let drag = null;
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
    canvas.addEventListener('pointerdown', (e) => {
      drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener('pointermove', (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y; drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) {
        const { s, u } = viewBasis(), k = cam.dist * 0.0015;
        for (let c = 0; c < 3; c++) cam.target[c] += (-dx * s[c] + dy * u[c]) * k;
      } else {
        cam.yaw -= dx * 0.008;
        cam.pitch = Math.max(-1.5, Math.min(1.5, cam.pitch + dy * 0.008));
      }
      draw();
    });
    const endDrag = () => { drag = null; };
    canvas.addEventListener('pointerup', endDrag); canvas.addEventListener('pointercancel', endDrag);
    canvas.addEventListener('wheel', (e) => {
      e.preventDefault();
      cam.dist = Math.max(sceneSize * 0.05, Math.min(sceneSize * 50, cam.dist * Math.exp(e.deltaY * 0.001)));
      draw();
    }, { passive: false });
  }

  // ---------- sizing: the canvas follows the window (headless reports a short height at first) ----------
  let lastSize = '';
  function resizeCheck() {
    const dpr = window.devicePixelRatio || 1;
    const barH = $('bar').offsetHeight;
    const H = Math.max(120, document.documentElement.clientHeight - barH);
    $('main').style.height = H + 'px';
    const w = Math.max(1, canvas.clientWidth), key = w + 'x' + H + '@' + dpr;
    if (key === lastSize) return false;
    lastSize = key;
    canvas.width = Math.round(w * dpr); canvas.height = Math.round(H * dpr);
    plots.forEach((P) => { P.base = null; });
    return true;
  }
  window.addEventListener('resize', () => { if (resizeCheck()) update(time); });

  // ---------- animation ----------
  let lastNow = null;
  function tick(now) {
    const resized = resizeCheck();
    if (playing) {
      if (lastNow !== null) {
        let t = time + (now - lastNow) / 1000 * speed;
        if (t > t1) t = t0 + ((t - t0) % Math.max(1e-9, t1 - t0));
        update(t);
      } else if (resized) update(time);
      lastNow = now;
    } else {
      lastNow = null;
      if (resized) update(time);
    }
    requestAnimationFrame(tick);
  }
  resizeCheck();
  update(time);
  window.kinodynViewer = { update, time: () => time, frozen };
  document.body.dataset.ready = '1';
  requestAnimationFrame(tick);
})();
