// nullspace 3-D view: a small WebGL 1 renderer (flat/Lambert shading, lines, translucent
// planes, an orbit camera). Data: VIEW3D (geometry per model, body poses and joints near a
// limit per run) and ANIMS (times, task frames, targets, constraints per run), both written
// by the report. World: z up, metres.
"use strict";
(function () {
  const RUN_COLORS = [[0.12, 0.47, 0.71], [0.58, 0.4, 0.74], [0.17, 0.63, 0.17], [0.55, 0.34, 0.29]];
  const AXIS = [[0.84, 0.15, 0.16], [0.17, 0.63, 0.17], [0.12, 0.47, 0.71]];
  const TARGET = [1.0, 0.5, 0.05], GUIDE = [0.33, 0.33, 0.33], LIMIT = [0.9, 0.15, 0.1];
  const BODY = [0.72, 0.74, 0.78], BG = [0.984, 0.984, 0.984];

  // ---- small vector and matrix helpers (4×4 column-major) ----
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const scl = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const len = a => Math.hypot(a[0], a[1], a[2]);
  const unit = a => { const l = len(a) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };
  function mul(a, b) {
    const o = new Float32Array(16);
    for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
      let s = 0; for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k]; o[c * 4 + r] = s;
    }
    return o;
  }
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / (near - far), -1, 0, 0, 2 * far * near / (near - far), 0]);
  }
  function lookAt(eye, c, up) {
    const z = unit(sub(eye, c)), x = unit(cross(up, z)), y = cross(z, x);
    return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
  }
  // 12 numbers (rotation by columns, translation) → 4×4
  const fromT = T => new Float32Array([T[0], T[1], T[2], 0, T[3], T[4], T[5], 0, T[6], T[7], T[8], 0, T[9], T[10], T[11], 1]);
  function fromPose(p, o) { // position + quaternion (x y z w) at offset o
    const x = p[o + 3], y = p[o + 4], z = p[o + 5], w = p[o + 6];
    return new Float32Array([
      1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
      2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
      2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
      p[o], p[o + 1], p[o + 2], 1]);
  }
  const apply = (M, v) => [M[0] * v[0] + M[4] * v[1] + M[8] * v[2] + M[12], M[1] * v[0] + M[5] * v[1] + M[9] * v[2] + M[13], M[2] * v[0] + M[6] * v[1] + M[10] * v[2] + M[14]];
  function decode(s, Type) {
    const bin = atob(s), u = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return new Type(u.buffer);
  }

  // ---- triangle soup in a body frame: positions and face normals ----
  function Soup() { this.p = []; this.n = []; }
  Soup.prototype.tri = function (a, b, c) {
    const n = unit(cross(sub(b, a), sub(c, a)));
    this.p.push(...a, ...b, ...c); this.n.push(...n, ...n, ...n);
  };
  Soup.prototype.quad = function (a, b, c, d) { this.tri(a, b, c); this.tri(a, c, d); };
  function box(s, M, [x, y, z]) {
    const v = (i, j, k) => apply(M, [(i - 0.5) * x, (j - 0.5) * y, (k - 0.5) * z]);
    s.quad(v(0, 0, 0), v(0, 1, 0), v(1, 1, 0), v(1, 0, 0)); s.quad(v(0, 0, 1), v(1, 0, 1), v(1, 1, 1), v(0, 1, 1));
    s.quad(v(0, 0, 0), v(1, 0, 0), v(1, 0, 1), v(0, 0, 1)); s.quad(v(0, 1, 0), v(0, 1, 1), v(1, 1, 1), v(1, 1, 0));
    s.quad(v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)); s.quad(v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1));
  }
  function cylinder(s, M, r, l, n = 24) {
    const at = (i, z) => apply(M, [r * Math.cos(2 * Math.PI * i / n), r * Math.sin(2 * Math.PI * i / n), z]);
    const top = apply(M, [0, 0, l / 2]), bottom = apply(M, [0, 0, -l / 2]);
    for (let i = 0; i < n; i++) {
      s.quad(at(i, -l / 2), at(i + 1, -l / 2), at(i + 1, l / 2), at(i, l / 2));
      s.tri(top, at(i, l / 2), at(i + 1, l / 2)); s.tri(bottom, at(i + 1, -l / 2), at(i, -l / 2));
    }
  }
  function sphere(s, M, r, nu = 16, nv = 10) {
    const at = (i, j) => {
      const th = Math.PI * j / nv, ph = 2 * Math.PI * i / nu;
      return apply(M, [r * Math.sin(th) * Math.cos(ph), r * Math.sin(th) * Math.sin(ph), r * Math.cos(th)]);
    };
    for (let j = 0; j < nv; j++) for (let i = 0; i < nu; i++) {
      if (j > 0) s.tri(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      if (j < nv - 1) s.tri(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  // a frame with z along b − a, at the midpoint
  function segmentFrame(a, b) {
    const z = unit(sub(b, a)), h = Math.abs(z[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    const x = unit(cross(h, z)), y = cross(z, x), m = scl(add(a, b), 0.5);
    return new Float32Array([...x, 0, ...y, 0, ...z, 0, ...m, 1]);
  }
  // the placement of a unit cylinder (radius 1, length 1, along z) as a segment a–b of radius r
  function segmentMatrix(a, b, r) {
    const M = segmentFrame(a, b), l = len(sub(b, a));
    for (let k = 0; k < 3; k++) { M[k] *= r; M[4 + k] *= r; M[8 + k] *= l; }
    return M;
  }
  function mesh(s, M, m, scale) {
    const q = decode(m.v, Uint16Array), idx = decode(m.i, Uint16Array), v = [];
    for (let k = 0; k < q.length; k += 3) {
      const p = [0, 1, 2].map(c => (m.lo[c] + q[k + c] / 65535 * (m.hi[c] - m.lo[c])) * scale[c]);
      v.push(apply(M, p));
    }
    for (let k = 0; k + 2 < idx.length; k += 3) s.tri(v[idx[k]], v[idx[k + 1]], v[idx[k + 2]]);
  }

  // ---- WebGL programs ----
  const SHADE_VS = "attribute vec3 p; attribute vec3 n; uniform mat4 VP, M; uniform vec3 L; uniform vec4 C; varying vec4 col;" +
    "void main() { gl_Position = VP * M * vec4(p, 1.0); vec3 w = normalize((M * vec4(n, 0.0)).xyz);" +
    " col = vec4(C.rgb * (0.38 + 0.62 * abs(dot(w, L))), C.a); }";
  const LINE_VS = "attribute vec3 p; attribute vec4 c; uniform mat4 VP; varying vec4 col; void main() { gl_Position = VP * vec4(p, 1.0); col = c; }";
  const FS = "precision mediump float; varying vec4 col; void main() { gl_FragColor = col; }";
  function program(gl, vs, fs) {
    const make = (type, src) => {
      const sh = gl.createShader(type); gl.shaderSource(sh, src); gl.compileShader(sh);
      if (!gl.getShaderParameter(sh, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(sh));
      return sh;
    };
    const pr = gl.createProgram();
    gl.attachShader(pr, make(gl.VERTEX_SHADER, vs)); gl.attachShader(pr, make(gl.FRAGMENT_SHADER, fs)); gl.linkProgram(pr);
    if (!gl.getProgramParameter(pr, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(pr));
    const loc = {};
    for (const a of ["p", "n", "c"]) loc[a] = gl.getAttribLocation(pr, a);
    for (const u of ["VP", "M", "L", "C"]) loc[u] = gl.getUniformLocation(pr, u);
    return { pr, loc };
  }
  const niceStep = x => { const e = Math.pow(10, Math.floor(Math.log10(x))), f = x / e; return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * e; };
  const fmt = x => (Math.abs(x) >= 1 ? x.toFixed(0) : Math.abs(x) >= 0.1 ? x.toFixed(1) : x.toPrecision(1)) + " m";

  function setup(root) {
    const id = root.dataset.anim, anims = (typeof ANIMS !== "undefined" ? ANIMS : {})[id], v3 = VIEW3D.anims[id];
    const canvas = root.querySelector("canvas"), labels = root.querySelector(".v3d-labels");
    const gl = canvas.getContext("webgl", { antialias: true }) || canvas.getContext("experimental-webgl");
    if (!gl || !anims || !v3) {
      root.dataset.gl = "none";
      root.querySelector(".v3d-stage").innerHTML = "<div class='v3d-nogl'>WebGL is not available in this browser: see the 2-D projections below.</div>";
      const d = root.parentNode.querySelector("details.anim2d"); if (d) d.open = true;
      return;
    }
    const geom = VIEW3D.geoms[v3.geom] || { parts: [], meshes: [] };
    const poses = e => {
      const u = decode(e.data, Uint16Array), p = new Float32Array(u.length);
      for (let i = 0; i < u.length; i++) {
        const k = i % 7, s = u[i] / 65535;
        p[i] = k < 3 ? e.lo[k] + s * (e.hi[k] - e.lo[k]) : 2 * s - 1;
      }
      for (let i = 0; i + 6 < p.length; i += 7) { // renormalize the quaternions
        const n = Math.hypot(p[i + 3], p[i + 4], p[i + 5], p[i + 6]) || 1;
        for (let k = 3; k < 7; k++) p[i + k] /= n;
      }
      return p;
    };
    const runs = anims.map((a, i) => Object.assign({}, a, v3.runs[i], { pose: poses(v3.runs[i].poses) }));
    const clock = runs.reduce((a, r) => (r.t[r.t.length - 1] > a.t[a.t.length - 1] ? r : a)).t;
    const t0 = clock[0], t1 = clock[clock.length - 1];
    const at = (r, t) => { let lo = 0, hi = r.t.length - 1; while (lo < hi) { const m = (lo + hi + 1) >> 1; if (r.t[m] <= t + 1e-12) lo = m; else hi = m - 1; } return lo; };

    // the scene's extent: every drawn point of every sample, the targets and constraints
    let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    const grow = p => { for (let c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], p[c]); hi[c] = Math.max(hi[c], p[c]); } };
    for (const r of runs) {
      for (const f of r.points) f.forEach(grow);
      for (const f of r.targets) f.forEach(l => grow(l.p));
      r.guides.forEach(l => grow(l.p));
    }
    if (!isFinite(lo[0])) { lo = [-1, -1, 0]; hi = [1, 1, 1]; }
    const center = scl(add(lo, hi), 0.5), radius = Math.max(0.6 * len(sub(hi, lo)), 0.05);
    const planar = hi[2] - lo[2] < 1e-6 * radius;
    const capR = 0.035 * radius;

    // the bodies' shapes: one buffer per part, in its body frame
    const parts = geom.parts.map(part => {
      const s = new Soup(), M = part.T ? fromT(part.T) : fromT([1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]);
      if (part.kind === "box") box(s, M, part.size);
      else if (part.kind === "cylinder") cylinder(s, M, part.r, part.l);
      else if (part.kind === "sphere") sphere(s, M, part.r);
      else if (part.kind === "mesh" && geom.meshes[part.mesh]) mesh(s, M, geom.meshes[part.mesh], part.scale);
      const pb = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, pb); gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(s.p), gl.STATIC_DRAW);
      const nb = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, nb); gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(s.n), gl.STATIC_DRAW);
      const c = part.color && part.color[3] > 0 ? part.color : null;
      return { body: part.body, pb, nb, count: s.p.length / 3, color: c };
    });
    // the skeleton's unit shapes
    const unitShape = make => {
      const s = new Soup(); make(s);
      const pb = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, pb); gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(s.p), gl.STATIC_DRAW);
      const nb = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, nb); gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(s.n), gl.STATIC_DRAW);
      return { pb, nb, count: s.p.length / 3 };
    };
    const I4 = fromT([1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]);
    const rod = unitShape(s => cylinder(s, I4, 1, 1, 16)), ball = unitShape(s => sphere(s, I4, 1, 14, 9));
    const skeleton = new Set(geom.skeleton || []);
    const shade = program(gl, SHADE_VS, FS), line = program(gl, LINE_VS, FS);
    const lineBuf = gl.createBuffer();

    // the ground grid at the lowest point (or z = 0), its cell a round number of metres
    const step = niceStep(radius / 3), zg = Math.min(0, lo[2]);
    const n = Math.ceil(1.4 * radius / step), gx = Math.round(center[0] / step) * step, gy = Math.round(center[1] / step) * step;
    const grid = [];
    for (let i = -n; i <= n; i++) {
      const g = i === 0 ? 0.72 : 0.85;
      grid.push([[gx + i * step, gy - n * step, zg], [gx + i * step, gy + n * step, zg], [g, g, g, 1]]);
      grid.push([[gx - n * step, gy + i * step, zg], [gx + n * step, gy + i * step, zg], [g, g, g, 1]]);
    }
    const axisLen = step;

    // the camera: orbit about a target
    const cam = { target: center.slice(), dist: 2.8 * radius, yaw: -0.96, pitch: 0.44 };
    const PRESETS = { front: [0, 0], side: [-Math.PI / 2, 0], top: [-Math.PI / 2, Math.PI / 2 - 1e-3], iso: [-0.96, 0.44] };
    function preset(name) { [cam.yaw, cam.pitch] = PRESETS[name]; cam.target = center.slice(); cam.dist = 2.8 * radius; draw(); }
    if (planar) [cam.yaw, cam.pitch] = PRESETS.top;
    function eyeOf() {
      const d = [Math.cos(cam.pitch) * Math.cos(cam.yaw), Math.cos(cam.pitch) * Math.sin(cam.yaw), Math.sin(cam.pitch)];
      return { eye: add(cam.target, scl(d, cam.dist)), dir: d };
    }

    const speedSel = root.querySelector(".v3d-speed"), layoutSel = root.querySelector(".v3d-layout");
    const scrub = root.querySelector(".v3d-scrub"), timeLabel = root.querySelector(".v3d-time"), button = root.querySelector(".v3d-play");
    const legend = root.querySelector(".v3d-legend");
    if (runs.length < 2) root.querySelector(".v3d-layout-label").style.display = "none";
    let t = t0, playing = false, last = null;

    function drawLines(VP, segs, mode) {
      const data = new Float32Array(segs.length * (mode === gl.LINES ? 14 : 21));
      let o = 0;
      for (const s of segs) {
        const pts = mode === gl.LINES ? [s[0], s[1]] : [s[0], s[1], s[2]], c = s[pts.length];
        for (const p of pts) { data.set(p, o); data.set(c.length === 4 ? c : [...c, 1], o + 3); o += 7; }
      }
      gl.useProgram(line.pr); gl.uniformMatrix4fv(line.loc.VP, false, VP);
      gl.bindBuffer(gl.ARRAY_BUFFER, lineBuf); gl.bufferData(gl.ARRAY_BUFFER, data, gl.DYNAMIC_DRAW);
      gl.enableVertexAttribArray(line.loc.p); gl.vertexAttribPointer(line.loc.p, 3, gl.FLOAT, false, 28, 0);
      gl.enableVertexAttribArray(line.loc.c); gl.vertexAttribPointer(line.loc.c, 4, gl.FLOAT, false, 28, 12);
      gl.drawArrays(mode, 0, o / 7);
      gl.disableVertexAttribArray(line.loc.c);
    }
    // a target or constraint: a point (a cross), a line (long segment), a plane (translucent square)
    // lines and planes are cut to the scene's box, enlarged by a quarter of its radius
    const m = 0.25 * radius, blo = lo.map(x => x - m), bhi = hi.map(x => x + m);
    function clip(p, d) { // the parameter range of p + s d inside the box
      let a = -Infinity, b = Infinity;
      for (let c = 0; c < 3; c++) {
        if (Math.abs(d[c]) < 1e-12) { if (p[c] < blo[c] || p[c] > bhi[c]) return null; continue; }
        const s0 = (blo[c] - p[c]) / d[c], s1 = (bhi[c] - p[c]) / d[c];
        a = Math.max(a, Math.min(s0, s1)); b = Math.min(b, Math.max(s0, s1));
      }
      return a < b ? [a, b] : null;
    }
    function locus(l, color, segs, tris) {
      const d = unit(l.d.some(x => x) ? l.d : [0, 0, 1]);
      if (l.kind === "point") {
        const e = 0.06 * radius;
        for (let c = 0; c < 3; c++) { const u = [0, 0, 0]; u[c] = e; segs.push([sub(l.p, u), add(l.p, u), color]); }
      } else if (l.kind === "line") {
        const r = clip(l.p, d);
        if (r) segs.push([add(l.p, scl(d, r[0])), add(l.p, scl(d, r[1])), color]);
        locus({ kind: "point", p: l.p, d: [0, 0, 0] }, color, segs, tris);
      } else {
        // in-plane axes: v the plane's most vertical direction, u horizontal; each cut to the box
        const p = add(center, scl(d, dot(sub(l.p, center), d)));
        let v = sub([0, 0, 1], scl(d, d[2]));
        if (len(v) < 1e-6) v = Math.abs(d[0]) < 0.9 ? cross(d, [1, 0, 0]) : cross(d, [0, 1, 0]);
        v = unit(v); const u = cross(v, d), ru = clip(p, u), rv = clip(p, v);
        if (!ru || !rv) return;
        const at = (a, b) => add(p, add(scl(u, a), scl(v, b)));
        const c = [...color, 0.16], q = [at(ru[1], rv[1]), at(ru[0], rv[1]), at(ru[0], rv[0]), at(ru[1], rv[0])];
        tris.push([q[0], q[1], q[2], c], [q[0], q[2], q[3], c]);
        for (let k = 0; k < 4; k++) segs.push([q[k], q[(k + 1) % 4], [...color, 0.6]]);
      }
    }
    function drawRobot(VP, L, r, j, alpha, tint) {
      gl.useProgram(shade.pr);
      gl.uniformMatrix4fv(shade.loc.VP, false, VP); gl.uniform3fv(shade.loc.L, L);
      const near = new Set(r.near[j] || []);
      for (const part of parts) {
        if (part.body >= r.nb) continue;
        const M = fromPose(r.pose, (j * r.nb + part.body) * 7);
        let c = part.color ? part.color.slice(0, 3) : BODY;
        if (tint) c = c.map((x, k) => 0.5 * x + 0.5 * RUN_COLORS[tint % 4][k]);
        if (near.has(part.body)) c = c.map((x, k) => 0.3 * x + 0.7 * LIMIT[k]);
        shape(part, M, [...c, alpha]);
      }
      // the skeleton: a rod per segment owned by a skeleton body, a ball at each joint
      const pts = r.points[j] || [];
      for (const [u, v] of r.links) {
        if (!skeleton.has(u) || !pts[u] || !pts[v]) continue;
        const c = near.has(u) ? LIMIT : u === 0 ? [0.6, 0.6, 0.6] : RUN_COLORS[tint % 4];
        if (len(sub(pts[v], pts[u])) > 1e-9) shape(rod, segmentMatrix(pts[u], pts[v], capR), [...c, alpha]);
        stats.rods++;
      }
      for (let b = 0; b < r.nb; b++) {
        if (!pts[b] || !(skeleton.has(b) || r.links.some(([u, v]) => v === b && skeleton.has(u)))) continue;
        const c = near.has(b) ? LIMIT : [0.93, 0.93, 0.93];
        shape(ball, fromT([capR * 1.35, 0, 0, 0, capR * 1.35, 0, 0, 0, capR * 1.35, ...pts[b]]), [...c, alpha]);
      }
      gl.disableVertexAttribArray(shade.loc.n);
    }
    function shape(s, M, color) {
      gl.uniformMatrix4fv(shade.loc.M, false, M); gl.uniform4fv(shade.loc.C, color);
      gl.bindBuffer(gl.ARRAY_BUFFER, s.pb); gl.enableVertexAttribArray(shade.loc.p); gl.vertexAttribPointer(shade.loc.p, 3, gl.FLOAT, false, 0, 0);
      gl.bindBuffer(gl.ARRAY_BUFFER, s.nb); gl.enableVertexAttribArray(shade.loc.n); gl.vertexAttribPointer(shade.loc.n, 3, gl.FLOAT, false, 0, 0);
      gl.drawArrays(gl.TRIANGLES, 0, s.count);
    }
    // the overlays of one run: its end-effector path, task frames and targets
    function runLines(r, i, j, segs, tris) {
      const color = RUN_COLORS[i % 4];
      if (r.frames.length) for (let m = 1; m <= j; m++) segs.push([r.triads[m - 1][0][0], r.triads[m][0][0], [...color, 0.8]]);
      for (const tr of r.triads[j] || []) for (let e = 0; e < 3; e++) segs.push([tr[0], add(tr[0], scl(tr[e + 1], 0.12 * radius)), AXIS[e]]);
      for (const l of r.targets[j] || []) locus(l, TARGET, segs, tris);
    }
    let stats = { parts: 0, lines: 0, rods: 0 };
    function draw() {
      const W = canvas.width, H = canvas.height, side = layoutSel.value === "side" && runs.length > 1;
      const views = side ? runs.map((_, i) => [i]) : [runs.map((_, i) => i)];
      gl.viewport(0, 0, W, H); gl.disable(gl.SCISSOR_TEST);
      gl.clearColor(BG[0], BG[1], BG[2], 1); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.enable(gl.DEPTH_TEST); gl.enable(gl.BLEND); gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      labels.innerHTML = ""; stats = { parts: 0, lines: 0, rods: 0 };
      const { eye, dir } = eyeOf(), w = W / views.length;
      const V = lookAt(eye, cam.target, [0, 0, 1]), P = perspective(0.7, w / H, cam.dist / 100, cam.dist * 10), VP = mul(P, V);
      const L = unit(add(dir, [0.3, 0.2, 0.6]));
      views.forEach((members, vi) => {
        gl.viewport(vi * w, 0, w, H); gl.enable(gl.SCISSOR_TEST); gl.scissor(vi * w, 0, w, H);
        // the ground and the world axes hide behind the robot; the overlays never do
        const ground = [], segs = [], tris = [];
        for (let c = 0; c < 3; c++) { const u = [0, 0, 0]; u[c] = axisLen; ground.push([[0, 0, zg], add([0, 0, zg], u), AXIS[c]]); }
        ground.push(...grid); // after the axes, which win where they overlap
        for (const g of runs[0].guides) locus(g, GUIDE, segs, tris);
        members.forEach(i => runLines(runs[i], i, at(runs[i], t), segs, tris));
        gl.depthMask(true);
        members.forEach((i, m) => { if (m === 0) { drawRobot(VP, L, runs[i], at(runs[i], t), 1, side ? i : 0); stats.parts += parts.length; } });
        drawLines(VP, ground, gl.LINES);
        gl.depthMask(false);
        if (tris.length) drawLines(VP, tris, gl.TRIANGLES);
        members.forEach((i, m) => { if (m > 0) { drawRobot(VP, L, runs[i], at(runs[i], t), 0.35, i); stats.parts += parts.length; } });
        gl.disable(gl.DEPTH_TEST); drawLines(VP, segs, gl.LINES); gl.enable(gl.DEPTH_TEST);
        stats.lines += ground.length + segs.length;
        gl.depthMask(true);
        // labels: the axes, the grid's cell, the runs
        const label = (text, p, cls) => {
          const c = mul(VP, fromT([1, 0, 0, 0, 1, 0, 0, 0, 1, ...p])), x = c[12] / c[15], y = c[13] / c[15];
          if (c[15] <= 0) return;
          const s = document.createElement("span"); s.className = cls; s.textContent = text;
          s.style.left = (100 * (vi * w + (x + 1) / 2 * w) / W) + "%"; s.style.top = (100 * (1 - y) / 2) + "%";
          s.style.color = cls === "axis" ? "rgb(" + AXIS["xyz".indexOf(text)].map(v => 255 * v).join(",") + ")" : "";
          labels.appendChild(s);
        };
        for (let c = 0; c < 3; c++) { const u = [0, 0, zg]; u[c] += 1.15 * axisLen; label("xyz"[c], u, "axis"); }
        const note = (text, cls, top) => {
          const s = document.createElement("span"); s.className = cls; s.textContent = text;
          s.style.left = (100 * (vi * w + 8) / W) + "%"; s.style.top = top + "px"; labels.appendChild(s);
        };
        const ended = i => t > runs[i].t[runs[i].t.length - 1] + 1e-12 ? " (stopped here)" : "";
        if (side) note(runs[members[0]].name + ended(members[0]), "run", 6);
        else members.forEach((i, m) => note((m ? "ghost: " : runs.length > 1 ? "solid: " : "") + runs[i].name + ended(i), "run", 6 + 17 * m));
        note("grid: " + fmt(step) + " squares", "scale", 6 + 17 * (side ? 1 : members.length));
      });
      timeLabel.textContent = "t = " + t.toFixed(3) + " s";
      scrub.value = Math.round(1000 * (t - t0) / Math.max(t1 - t0, 1e-12));
      root.dataset.glparts = stats.parts; root.dataset.gllines = stats.lines; root.dataset.glrods = stats.rods; root.dataset.glt = t.toFixed(3);
    }
    legend.textContent = "Links from the model's shapes (capsules where it has none); red: a joint within 5 % of a position limit; " +
      "task frames x red, y green, z blue; orange: task targets; grey: constraints; coloured line: the path of the first task frame.";

    // playback at real time × speed, looping
    function tick(now) {
      if (!playing) { last = null; return; }
      if (last !== null) {
        t += (now - last) / 1000 * Number(speedSel.value);
        if (t > t1) t = t0 + (t - t0) % Math.max(t1 - t0, 1e-9);
      }
      last = now; draw(); requestAnimationFrame(tick);
    }
    button.onclick = () => { playing = !playing; button.textContent = playing ? "pause" : "play"; if (playing) requestAnimationFrame(tick); };
    scrub.oninput = () => { t = t0 + scrub.value / 1000 * (t1 - t0); draw(); };
    layoutSel.onchange = draw;
    root.querySelectorAll("[data-view]").forEach(b => { b.onclick = () => preset(b.dataset.view); });

    // orbit (drag), pan (shift or right drag), zoom (wheel)
    let drag = null;
    canvas.addEventListener("contextmenu", e => e.preventDefault());
    canvas.addEventListener("pointerdown", e => { drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 }; try { canvas.setPointerCapture(e.pointerId); } catch (_) { /* a synthetic event */ } });
    canvas.addEventListener("pointerup", () => { drag = null; });
    canvas.addEventListener("pointermove", e => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y; drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) {
        const { dir } = eyeOf(), x = unit(cross([0, 0, 1], dir)), y = cross(dir, x), k = 2 * cam.dist * Math.tan(0.35) / canvas.clientHeight;
        cam.target = add(cam.target, add(scl(x, -dx * k), scl(y, dy * k)));
      } else {
        cam.yaw -= dx * 0.01; cam.pitch = Math.max(-1.5707, Math.min(1.5707, cam.pitch + dy * 0.01));
      }
      draw();
    });
    canvas.addEventListener("wheel", e => { e.preventDefault(); cam.dist *= Math.exp(e.deltaY * 0.001); draw(); }, { passive: false });

    // a link to a view: #view3d:t=0.7,view=iso,layout=side,speed=0.5
    if (location.hash.startsWith("#view3d:")) {
      const o = {};
      for (const kv of location.hash.slice(8).split(",")) { const [k, v] = kv.split("="); o[k] = v; }
      if (o.view in PRESETS) [cam.yaw, cam.pitch] = PRESETS[o.view];
      if (o.layout) layoutSel.value = o.layout;
      if (o.speed) speedSel.value = o.speed;
      if (o.t && isFinite(Number(o.t))) t = Math.min(Math.max(Number(o.t), t0), t1);
      if (root === document.querySelector(".v3d")) root.scrollIntoView();
    }
    draw();
    root.dataset.gl = "webgl";
    root.view3d = { draw, setTime: x => { t = x; draw(); }, t0, t1, gl, preset };
  }

  // what the canvas shows: pixels unlike the background, and a hash (for the browser test)
  function readback(v) {
    const gl = v.gl, W = gl.drawingBufferWidth, H = gl.drawingBufferHeight, px = new Uint8Array(W * H * 4);
    gl.readPixels(0, 0, W, H, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let lit = 0, h = 2166136261;
    const bg = BG.map(x => Math.round(255 * x));
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 12) lit++;
      h = Math.imul(h ^ px[i] ^ (px[i + 1] << 8) ^ (px[i + 2] << 16), 16777619) >>> 0;
    }
    return [lit, h];
  }

  for (const root of document.querySelectorAll(".v3d")) {
    try { setup(root); } catch (e) { root.dataset.gl = "error"; root.dataset.glerror = String(e); throw e; }
    // #test3d: draw the first instant, then 0.25 s of playback later, and record both
    if (location.hash === "#test3d" && root.view3d) {
      const v = root.view3d;
      v.setTime(v.t0); const [lit0, h0] = readback(v);
      v.setTime(Math.min(v.t0 + 0.25, v.t1)); const [lit1, h1] = readback(v);
      // then the controls: an orbit drag, a pan (shift-drag), the wheel, a preset view
      const c = root.querySelector("canvas"), r = c.getBoundingClientRect();
      const drag = (shiftKey) => {
        const at = (type, dx) => c.dispatchEvent(new PointerEvent(type, { clientX: r.left + 200 + dx, clientY: r.top + 200, pointerId: 1, button: 0, shiftKey, bubbles: true }));
        at("pointerdown", 0); at("pointermove", 80); at("pointerup", 80);
        return readback(v)[1];
      };
      const h2 = drag(false), h3 = drag(true);
      c.dispatchEvent(new WheelEvent("wheel", { deltaY: 300, bubbles: true, cancelable: true }));
      const h4 = readback(v)[1];
      root.querySelector("[data-view=top]").click();
      const h5 = readback(v)[1];
      Object.assign(root.dataset, { gllit0: lit0, gllit1: lit1, glhash0: h0, glhash1: h1, glorbit: h2, glpan: h3, glzoom: h4, glpreset: h5 });
    }
  }
  if (location.hash === "#play") document.querySelectorAll(".v3d-play").forEach(b => b.click());
})();
