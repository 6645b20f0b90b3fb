const COLORS = ["#1f77b4", "#9467bd", "#2ca02c", "#8c564b"];
const AXES = ["#d62728", "#2ca02c", "#1f77b4"], TARGET = "#ff7f0e", GUIDE = "#555";
function setup(id, runs) {
  const root = document.getElementById(id);
  const canvas = root.querySelector("canvas"), ctx = canvas.getContext("2d");
  const scrub = root.querySelector(".scrub"), label = root.querySelector(".time");
  const button = root.querySelector(".play"), view = root.querySelector(".view");
  // one clock for all runs: the samples of the run that lasts longest; each run shows its
  // last sample at or before that time (a run that stopped early stays where it stopped)
  const clock = runs.reduce((a, r) => (r.t[r.t.length - 1] > a.t[a.t.length - 1] ? r : a)).t;
  const n = clock.length;
  const at = (r, t) => { let lo = 0, hi = r.t.length - 1; while (lo < hi) { const m = (lo + hi + 1) >> 1; if (r.t[m] <= t + 1e-12) lo = m; else hi = m - 1; } return lo; };
  const boxes = {};
  let k = 0, playing = false;
  // the view plane: screen axes a (right) and b (up); c points out of or into the screen
  function axes() {
    const a = "xyz".indexOf(view.value[0]), b = "xyz".indexOf(view.value[1]);
    return [a, b, 3 - a - b, (b - a + 3) % 3 === 1 ? 1 : -1];
  }
  // does a line (direction d) or plane (normal d) fix world coordinate i?
  function fixes(l, i) {
    const dn = Math.hypot(...l.d);
    return l.kind === "point" || (l.kind === "line" ? Math.abs(l.d[i]) < 1e-9 * dn : Math.abs(l.d[i]) > 0.999 * dn);
  }
  function bounds() {
    if (boxes[view.value]) return boxes[view.value];
    const [a, b] = axes(), lo = [0, 0], hi = [0, 0];
    const add = (p, ua, ub) => {
      if (ua) { lo[0] = Math.min(lo[0], p[a]); hi[0] = Math.max(hi[0], p[a]); }
      if (ub) { lo[1] = Math.min(lo[1], p[b]); hi[1] = Math.max(hi[1], p[b]); }
    };
    const locus = l => add(l.p, fixes(l, a), fixes(l, b));
    for (const r of runs) {
      for (const f of r.points) for (const p of f) add(p, true, true);
      for (const f of r.targets) f.forEach(locus);
      r.guides.forEach(locus);
    }
    const s = Math.max(hi[0] - lo[0], hi[1] - lo[1], 1e-6) * 1.25;
    return (boxes[view.value] = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, s]);
  }
  function draw() {
    const [a, b, c, out] = axes(), [cx, cy, s] = bounds();
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    const w = canvas.width / runs.length, h = canvas.height, scale = Math.min(w, h) / s, L = 0.08 * s * scale;
    const count = { targets: 0, guides: 0, links: 0, triads: 0 };
    runs.forEach((r, i) => {
      const j = at(r, clock[k]), ox = w * i + w / 2, oy = h / 2;
      const X = p => ox + (p[a] - cx) * scale, Y = p => oy - (p[b] - cy) * scale;
      ctx.save(); ctx.beginPath(); ctx.rect(w * i, 0, w, h); ctx.clip();
      ctx.font = "11px sans-serif"; ctx.lineCap = "round"; ctx.lineJoin = "round";
      // a target or a constraint, projected on the view plane (false: not drawable here)
      const locus = (l, color, dashed) => {
        const dn = Math.hypot(...l.d) || 1, px = X(l.p), py = Y(l.p);
        let dir = null;
        if (l.kind === "line" && Math.hypot(l.d[a], l.d[b]) > 1e-9 * dn) dir = [l.d[a], l.d[b]];
        if (l.kind === "plane") { if (Math.abs(l.d[c]) > 1e-9 * dn) return false; dir = [-l.d[b], l.d[a]]; }
        ctx.strokeStyle = ctx.fillStyle = color; ctx.lineWidth = 1.5; ctx.setLineDash(dashed ? [6, 4] : []);
        ctx.beginPath();
        if (dir) {
          const m = Math.hypot(dir[0], dir[1]), R = 4 * (w + h), ux = dir[0] / m, uy = dir[1] / m;
          ctx.moveTo(px - R * ux, py + R * uy); ctx.lineTo(px + R * ux, py - R * uy);
          ctx.stroke();
        } else {
          ctx.setLineDash([]); ctx.lineWidth = 2;
          ctx.moveTo(px - 7, py - 7); ctx.lineTo(px + 7, py + 7); ctx.moveTo(px + 7, py - 7); ctx.lineTo(px - 7, py + 7);
          ctx.stroke(); ctx.beginPath(); ctx.arc(px, py, 10, 0, 7); ctx.stroke();
        }
        ctx.setLineDash([]);
        const lx = Math.min(Math.max(px, w * i + 8), w * (i + 1) - 60), ly = Math.min(Math.max(py, 30), h - 24);
        if (dir) ctx.fillText(l.label, lx + 6, ly - 6);
        else ctx.fillText(l.label, lx - 14 - ctx.measureText(l.label).width, ly - 8);
        return true;
      };
      for (const g of r.guides) if (locus(g, GUIDE, false)) count.guides++;
      // the path of the first marked frame so far
      if (r.frames.length) {
        ctx.strokeStyle = COLORS[i % 4]; ctx.globalAlpha = 0.4; ctx.lineWidth = 1.5; ctx.beginPath();
        for (let m = 0; m <= j; m++) { const p = r.triads[m][0][0]; m ? ctx.lineTo(X(p), Y(p)) : ctx.moveTo(X(p), Y(p)); }
        ctx.stroke(); ctx.globalAlpha = 1;
      }
      // the links: one segment per body, from its joint to its children's joints and frames
      const pts = r.points[j] || [];
      for (const [u, v] of r.links) {
        ctx.strokeStyle = u === 0 ? "#999" : COLORS[i % 4]; ctx.lineWidth = u === 0 ? 6 : 5;
        ctx.beginPath(); ctx.moveTo(X(pts[u]), Y(pts[u])); ctx.lineTo(X(pts[v]), Y(pts[v])); ctx.stroke();
        count.links++;
      }
      // the base and the joints: circles (revolute) and squares (prismatic)
      ctx.fillStyle = "#999"; ctx.fillRect(X(pts[0]) - 9, Y(pts[0]) - 3, 18, 6);
      ctx.strokeStyle = "#222"; ctx.lineWidth = 1.5; ctx.fillStyle = "#fff";
      for (const [m, kind] of r.joints) {
        const x = X(pts[m]), y = Y(pts[m]);
        ctx.beginPath(); if (kind === "r") ctx.arc(x, y, 5, 0, 7); else ctx.rect(x - 5, y - 5, 10, 10);
        ctx.fill(); ctx.stroke();
      }
      // the task targets, over the robot
      for (const g of r.targets[j] || []) if (locus(g, TARGET, true)) count.targets++;
      // the marked frames: x red, y green, z blue; an axis normal to the view is ⊙ or ⊗
      r.frames.forEach((name, f) => {
        const tr = (r.triads[j] || [])[f];
        if (!tr) return;
        const x = X(tr[0]), y = Y(tr[0]);
        for (let e = 0; e < 3; e++) {
          const v = tr[e + 1], dx = v[a] * L, dy = -v[b] * L;
          ctx.strokeStyle = ctx.fillStyle = AXES[e]; ctx.lineWidth = 2; ctx.beginPath();
          if (Math.hypot(dx, dy) > 3) { ctx.moveTo(x, y); ctx.lineTo(x + dx, y + dy); ctx.stroke(); }
          else {
            ctx.arc(x, y, 4, 0, 7); ctx.stroke(); ctx.beginPath();
            if (v[c] * out > 0) { ctx.arc(x, y, 1.5, 0, 7); ctx.fill(); }
            else { ctx.moveTo(x - 3, y - 3); ctx.lineTo(x + 3, y + 3); ctx.moveTo(x + 3, y - 3); ctx.lineTo(x - 3, y + 3); ctx.stroke(); }
          }
        }
        ctx.fillStyle = "#333"; ctx.fillText(name, x + 8, y + 14);
        count.triads++;
      });
      const ended = clock[k] > r.t[r.t.length - 1] + 1e-12 ? " (the run stopped here)" : "";
      ctx.fillStyle = "#333"; ctx.font = "13px sans-serif";
      ctx.fillText(r.name + ", t = " + r.t[j].toFixed(3) + " s" + ended, w * i + 8, 18);
      ctx.font = "11px sans-serif"; ctx.fillStyle = "#666";
      ctx.fillText("dashed orange: task targets; grey: constraints; axes x red, y green, z blue", w * i + 8, h - 8);
      ctx.restore();
      if (i) { ctx.strokeStyle = "#ccc"; ctx.lineWidth = 1; ctx.beginPath(); ctx.moveTo(w * i, 0); ctx.lineTo(w * i, h); ctx.stroke(); }
    });
    const t = clock[k];
    label.textContent = "t = " + t.toFixed(3) + " s"; scrub.value = Math.round(1000 * k / Math.max(n - 1, 1));
    root.dataset.frame = k;
    for (const key in count) root.dataset[key] = count[key];
  }
  function tick() { if (!playing) return; k = (k + 1) % n; draw(); requestAnimationFrame(tick); }
  button.onclick = () => { playing = !playing; button.textContent = playing ? "pause" : "play"; if (playing) tick(); };
  scrub.oninput = () => { k = Math.round(scrub.value / 1000 * (n - 1)); draw(); };
  view.onchange = draw;
  draw();
}
for (const id in ANIMS) setup(id, ANIMS[id]);
// #play starts every animation (used by the browser test)
if (location.hash === "#play") document.querySelectorAll(".play").forEach(b => b.click());
