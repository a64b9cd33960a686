// fairspline editor: page logic.  The server solves (interpolate, fit, target, fair, export);
// curvemath.js samples the returned curve for the display, so the comb and graphs redraw
// without a second round trip.
import { makeCurve, sample, nearestParam, evaluate } from "/static/curvemath.js";

const $ = (id) => document.getElementById(id);
const SVGNS = "http://www.w3.org/2000/svg";

// ------------------------------------------------------------------ state
const design = {
  name: "untitled",
  points: [],            // [[x, y], ...] the paper's P
  method: "natural",     // natural | gradients | fit
  gradIndexSpec: "0, 1, -2, -1",
  parametrization: "uniform",  // uniform (paper) | chord | centripetal
  closed: false,
  grads: [],             // gradients method: 4 vectors, aligned with the resolved indices
  fitGrads: [],          // fit method: one vector per point
  target: null,          // {kind, options..., doc}
  curve: null,           // accepted free curve (after Modify + Accept), else null
};
let current = null;      // {doc, c (curvemath), report, samples}
let compare = null;      // {original: {...}, modified: {...}, result}
let targetInfo = null;   // response of /api/target for the current curve
let view = { cx: 0, cy: 0, scale: 1 };   // world centre and pixels per unit
let combBase = 1, radiusBase = 1;
let radiusCap = Infinity;  // radius plot lines end here (the display's limit value)
const history = { undo: [], redo: [] };
let dragging = null;
let fairJob = null;
window.__fsLatency = [];  // drag-to-redrawn-comb durations (ms), read by the tests
window.__fsTimings = { request: [], sample: [], draw: [] };  // the parts of one redraw (ms)
function timing(kind, ms) {
  const list = window.__fsTimings[kind];
  list.push(ms);
  if (list.length > 500) list.shift();
}

// ------------------------------------------------------------------ helpers
function setStatus(text, isError = false) {
  const el = $("status");
  el.textContent = text;
  el.classList.toggle("error", isError);
  el.title = text;
}

async function api(path, body) {
  const res = await fetch(path, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
  });
  if (!res.ok) {
    let msg = `${res.status}`;
    try { msg = (await res.json()).detail || msg; } catch (e) { /* not JSON */ }
    const err = new Error(msg);
    err.status = res.status;
    throw err;
  }
  return res.json();
}

const fmt = (v, d = 4) => (v === null || v === undefined || Number.isNaN(v) ? "–" :
  Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(2) : (+v).toFixed(d));
// axis labels: three significant digits of the axis span, short enough for the margin
const tick = (v, step) => {
  if (Math.abs(v) < 1e-9 * step) return "0";
  const a = Math.abs(v);
  if (a >= 1e6 || a < 1e-4) return v.toExponential(1);
  return v.toFixed(Math.max(0, -Math.floor(Math.log10(step) + 1e-9)));
};
const niceStep = (span, n) => {
  const raw = span / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
  return [1, 2, 5, 10].map((f) => f * mag).find((v) => v >= raw);
};
const pct = (v) => (v === null || v === undefined ? "–" : `${(100 * v).toFixed(2)} %`);
const clone = (o) => JSON.parse(JSON.stringify(o));

function resolvedIndices() {
  const m = design.points.length;
  const parts = design.gradIndexSpec.split(/[\s,;]+/).filter(Boolean).map(Number);
  if (parts.length !== 4 || parts.some((v) => !Number.isInteger(v))) return null;
  const idx = parts.map((v) => (v < 0 ? m + v : v));
  if (idx.some((v) => v < 0 || v >= m) || new Set(idx).size !== 4) return null;
  return idx;
}

function liveSystem() {
  const m = design.points.length;
  let unknowns = m + 4;
  let eq = m + 4;
  if (design.method === "gradients") eq = m + 4;
  if (design.method === "fit") eq = 2 * m;
  if (design.closed && design.method === "natural") { eq = m; unknowns = m; }  // periodic: no end conditions
  const kind = eq === unknowns ? "determined" : eq < unknowns ? "underdetermined" : "overdetermined";
  return { eq, unknowns, kind };
}

// ------------------------------------------------------------------ undo / redo
function snapshot() { return clone(design); }
function pushHistory() {
  history.undo.push(snapshot());
  if (history.undo.length > 200) history.undo.shift();
  history.redo.length = 0;
  updateUndoButtons();
}
function restore(s) {
  Object.assign(design, clone(s));
  syncControls();
  regenerate();
}
function undo() {
  if (!history.undo.length) return;
  history.redo.push(snapshot());
  restore(history.undo.pop());
  updateUndoButtons();
}
function redo() {
  if (!history.redo.length) return;
  history.undo.push(snapshot());
  restore(history.redo.pop());
  updateUndoButtons();
}
function updateUndoButtons() {
  $("btn-undo").disabled = !history.undo.length;
  $("btn-redo").disabled = !history.redo.length;
}

// ------------------------------------------------------------------ generation (coalesced)
let inflight = 0, pending = false, genSeq = 0, appliedSeq = 0, lastEventSeq = 0;
const dragMarks = [];   // {seq, name}

function requestBody() {
  const P = design.points;
  if (design.method === "fit") return ["/api/fit", { points: P, gradients: design.fitGrads, parametrization: design.parametrization }];
  if (design.method === "gradients") {
    const idx = resolvedIndices();
    if (!idx) throw new Error("gradient indices must be four distinct point indices");
    return ["/api/interpolate", { points: P, method: "gradients", parametrization: design.parametrization, closed: design.closed,
      gradients: idx.map((i, k) => ({ index: i, vector: design.grads[k] })) }];
  }
  return ["/api/interpolate", { points: P, method: "natural", parametrization: design.parametrization, closed: design.closed }];
}

async function regenerate() {
  if (design.curve) { // an accepted, modified curve is shown as it is
    showCurve(design.curve, current && current.report, lastEventSeq);
    return;
  }
  // Up to two requests in flight: a drag event need not wait for the previous answer, and
  // an answer older than one already shown is dropped.
  if (inflight >= 2) { pending = true; return; }
  if (design.points.length < (design.method === "fit" ? 1 : 2)) {
    current = null; drawAll(); return;
  }
  inflight++;
  const covers = lastEventSeq;
  const seq = ++genSeq;
  try {
    const [path, body] = requestBody();
    const t0 = performance.now();
    const out = await api(path, body);
    timing("request", performance.now() - t0);
    if (seq > appliedSeq) {
      appliedSeq = seq;
      showCurve(out.curve, out.report, covers);
      setStatus(`${design.points.length} points · ${out.report.system}`);
    }
  } catch (e) {
    if (seq > appliedSeq) setStatus(e.message, true);
  } finally {
    inflight--;
    if (pending) { pending = false; regenerate(); }
  }
}

function showCurve(doc, report, covers) {
  const t0 = performance.now();
  const c = makeCurve(doc);
  const m = stationCount(c);
  current = { doc, c, report, samples: sample(c, m) };
  const t1 = performance.now();
  drawAll();
  timing("sample", t1 - t0);
  timing("draw", performance.now() - t1);
  finishMarks(covers);
  scheduleTargetRefresh();
}

function stationCount(c) {
  const want = +$("stations").value;
  return Math.max(want, Math.min(2000, 8 * (c.breaks.length - 1) + 1));
}

function finishMarks(covers) {
  // Measure from each drag event this draw reflects to the next frame after the redraw.
  const done = [];
  while (dragMarks.length && dragMarks[0].seq <= covers) done.push(dragMarks.shift());
  if (!done.length) return;
  requestAnimationFrame(() => {
    for (const d of done) {
      try {
        const m = performance.measure("drag-to-comb", d.name);
        window.__fsLatency.push(m.duration);
      } catch (e) { /* mark cleared */ }
      performance.clearMarks(d.name);
    }
  });
}

// ------------------------------------------------------------------ view transform
const svg = $("curve-svg");
// The view size is read once per redraw: reading layout after each DOM write would force a
// synchronous re-layout per point (it made a redraw ~4x slower).
let viewSize = null;
function size() {
  if (!viewSize) { const r = svg.getBoundingClientRect(); viewSize = [r.width, r.height]; }
  return viewSize;
}
function toScreen(x, y) {
  const [w, h] = size();
  return [w / 2 + (x - view.cx) * view.scale, h / 2 - (y - view.cy) * view.scale];
}
function toWorld(sx, sy) {
  const [w, h] = size();
  return [view.cx + (sx - w / 2) / view.scale, view.cy - (sy - h / 2) / view.scale];
}
function fitView() {
  const pts = design.points.slice();
  if (current) for (let i = 0; i < current.samples.m; i += 4) pts.push([current.samples.x[i], current.samples.y[i]]);
  if (!pts.length) return;
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const [x, y] of pts) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
  const [w, h] = size();
  const dx = Math.max(x1 - x0, 1e-9), dy = Math.max(y1 - y0, 1e-9);
  view.scale = 0.62 * Math.min(w / dx, h / dy);
  view.cx = (x0 + x1) / 2; view.cy = (y0 + y1) / 2;
  drawAll();
}
function autoScales() {
  // comb: the largest tooth 18 % of the view's smaller side at 1x; radius plot: the largest
  // finite radius 35 %.
  if (!current) return;
  const [w, h] = size();
  const span = Math.min(w, h) / view.scale;
  let kmax = 0;
  const s = current.samples;
  const radii = [];
  for (let i = 0; i < s.m; i++) {
    kmax = Math.max(kmax, Math.abs(s.kappa[i]));
    if (Math.abs(s.radius[i]) < s.radiusLimit) radii.push(Math.abs(s.radius[i]));
  }
  // the radius grows without bound towards straight parts and natural ends: scale by the
  // 80th percentile so the bulk of the plot is readable
  radii.sort((a, b) => a - b);
  const rmax = radii.length ? radii[Math.floor(0.8 * (radii.length - 1))] : 0;
  combBase = kmax > 0 ? (0.18 * span) / kmax : 1;
  radiusBase = rmax > 0 ? (0.09 * span) / rmax : 1;
  radiusCap = rmax > 0 ? 4 * rmax : Infinity;
}

// ------------------------------------------------------------------ drawing
function pathFromXY(xs, ys, n) {
  let d = "";
  for (let i = 0; i < n; i++) {
    const [sx, sy] = toScreen(xs[i], ys[i]);
    d += (i ? "L" : "M") + sx.toFixed(1) + " " + sy.toFixed(1);
  }
  return d;
}

function combPaths(s, scale) {
  let teeth = "", env = "";
  for (let i = 0; i < s.m; i++) {
    const k = s.kappa[i] * scale;
    // outward: opposite to the centre of curvature (which lies along +n / kappa)
    const ex = s.x[i] - s.nx[i] * k, ey = s.y[i] - s.ny[i] * k;
    const [ax, ay] = toScreen(s.x[i], s.y[i]);
    const [bx, by] = toScreen(ex, ey);
    teeth += `M${ax.toFixed(1)} ${ay.toFixed(1)}L${bx.toFixed(1)} ${by.toFixed(1)}`;
    env += (i ? "L" : "M") + bx.toFixed(1) + " " + by.toFixed(1);
  }
  return [teeth, env];
}

function linesAlongNormal(s, values, scale, every = 1, outward = false) {
  // values along +n (signed); outward: |values| on the side away from the centre of curvature
  let d = "";
  for (let i = 0; i < s.m; i += every) {
    const v = outward ? -Math.abs(values[i]) * scale * (s.kappa[i] < 0 ? -1 : 1) : values[i] * scale;
    const [ax, ay] = toScreen(s.x[i], s.y[i]);
    const [bx, by] = toScreen(s.x[i] + s.nx[i] * v, s.y[i] + s.ny[i] * v);
    d += `M${ax.toFixed(1)} ${ay.toFixed(1)}L${bx.toFixed(1)} ${by.toFixed(1)}`;
  }
  return d;
}

function combScale() { return combBase * Math.pow(10, +$("comb-scale").value); }
function radiusScale() { return radiusBase * Math.pow(10, +$("radius-scale").value); }

function el(tag, attrs, parent) {
  const e = document.createElementNS(SVGNS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}

function drawGrid() {
  const g = $("layer-grid");
  g.replaceChildren();
  const [w, h] = size();
  const target = 80 / view.scale;
  const step = Math.pow(10, Math.floor(Math.log10(target)));
  const st = [1, 2, 5, 10].map((f) => f * step).find((v) => v >= target) || step;
  const [x0, y1] = toWorld(0, 0), [x1, y0] = toWorld(w, h);
  let d = "";
  for (let x = Math.ceil(x0 / st) * st; x <= x1; x += st) { const [sx] = toScreen(x, 0); d += `M${sx.toFixed(1)} 0V${h}`; }
  for (let y = Math.ceil(y0 / st) * st; y <= y1; y += st) { const [, sy] = toScreen(0, y); d += `M0 ${sy.toFixed(1)}H${w}`; }
  el("path", { d, class: "grid" }, g);
}

function drawAll() {
  viewSize = null;
  size();
  drawGrid();
  const s = current && current.samples;
  const show = (id) => $(id).checked;
  const cs = combScale(), rs = radiusScale();
  if (s) {
    $("curve-path").setAttribute("d", pathFromXY(s.x, s.y, s.m));
    $("curve-path").classList.toggle("modified", !!compare || !!design.curve);
    const [teeth, env] = show("show-comb") ? combPaths(s, cs) : ["", ""];
    $("comb-path").setAttribute("d", teeth);
    $("comb-envelope").setAttribute("d", env);
    $("radius-path").setAttribute("d", show("show-radius") ? linesAlongNormal(s, s.radius.map((r) => Math.max(-radiusCap, Math.min(radiusCap, r))), rs, 1) : "");
    $("deriv-path").setAttribute("d", show("show-deriv") ? linesAlongNormal(s, s.speed, 0.5, Math.max(1, Math.round(s.m / 120)), true) : "");
    const cp = current.doc.control_points;
    $("polygon-path").setAttribute("d", show("show-polygon") ? pathFromXY(cp.map((q) => q[0]), cp.map((q) => q[1]), cp.length) : "");
  } else {
    for (const id of ["curve-path", "comb-path", "comb-envelope", "radius-path", "deriv-path", "polygon-path"]) $(id).setAttribute("d", "");
  }
  // original curve while comparing
  const go = $("layer-original");
  go.replaceChildren();
  if (compare) {
    const o = compare.original.samples;
    el("path", { d: pathFromXY(o.x, o.y, o.m), class: "orig-curve" }, go);
    if (show("show-comb")) {
      const [, env] = combPaths(o, cs);
      el("path", { d: env, class: "orig-comb" }, go);
    }
  }
  // knots
  const gk = $("layer-knots");
  gk.replaceChildren();
  if (s && show("show-knots")) {
    for (const k of s.knots) {
      const [sx, sy] = toScreen(k.x, k.y);
      el("circle", { cx: sx.toFixed(1), cy: sy.toFixed(1), r: 2.6, class: "knot" }, gk);
    }
  }
  drawHandles();
  drawPoints();
  drawGraph();
  drawLegend();
}

function drawPoints() {
  const g = $("layer-points");
  g.replaceChildren();
  const scr = design.points.map(([x, y]) => toScreen(x, y));
  // smaller marks when the points crowd (median spacing on screen), so the curve stays visible
  const gaps = scr.slice(1).map((p, i) => Math.hypot(p[0] - scr[i][0], p[1] - scr[i][1])).sort((a, b) => a - b);
  const gap = gaps.length ? gaps[gaps.length >> 1] : 100;
  const r = Math.max(2.5, Math.min(5.5, gap / 3));
  scr.forEach(([sx, sy], i) => {
    const c = el("circle", { cx: sx.toFixed(1), cy: sy.toFixed(1), r, class: "point", "data-index": i }, g);
    if (selected === i) c.classList.add("selected");
  });
}

function gradientList() {
  // [{i, vec, setter}] of the handles shown for the current method
  if (design.method === "gradients") {
    const idx = resolvedIndices();
    if (!idx) return [];
    return idx.map((i, k) => ({ i, k, vec: design.grads[k] }));
  }
  if (design.method === "fit") return design.points.map((_, i) => ({ i, k: i, vec: design.fitGrads[i] }));
  return [];
}

const HANDLE = 1 / 3;   // handles show dR/dt / 3, like the inner control points of a cubic Bezier
function drawHandles() {
  const g = $("layer-handles");
  g.replaceChildren();
  for (const { i, k, vec } of gradientList()) {
    if (!vec) continue;
    const [px, py] = design.points[i];
    const [ax, ay] = toScreen(px, py);
    const [bx, by] = toScreen(px + vec[0] * HANDLE, py + vec[1] * HANDLE);
    el("line", { x1: ax, y1: ay, x2: bx, y2: by, class: "handle-line" }, g);
    el("circle", { cx: bx.toFixed(1), cy: by.toFixed(1), r: 5, class: "handle", "data-grad": k }, g);
  }
}

function drawLegend() {
  const parts = [`<i style="background:var(--curve)"></i>curve`];
  if ($("show-comb").checked) parts.push(`<i style="background:var(--comb)"></i>curvature comb`);
  if ($("show-radius").checked) parts.push(`<i style="background:var(--radius)"></i>radius${Number.isFinite(radiusCap) ? ` (shown up to ${fmt(radiusCap, 1)})` : ""}`);
  if ($("show-deriv").checked) parts.push(`<i style="background:var(--deriv)"></i>|R′|`);
  if (compare) parts.push(`<i style="background:var(--orig)"></i>original`);
  if (current) parts.push(`&nbsp; perimeter <b>${fmt(current.samples.perimeter, 3)}</b>`);
  $("curve-legend").innerHTML = parts.join("");
}

// ------------------------------------------------------------------ distribution graph
const gsvg = $("graph-svg");
function drawGraph() {
  gsvg.replaceChildren();
  if (!current) return;
  const r = gsvg.getBoundingClientRect();
  const W = r.width, H = r.height, ml = 52, mr = 10, mt = 8, mb = 26;
  const q = $("graph-quantity").value;
  const series = [];
  const pick = (s) => (q === "radius" ? s.radius : s.kappa);
  const limit = current.samples.radiusLimit;
  if (compare) series.push({ s: compare.original.samples, cls: "original", v: pick(compare.original.samples) });
  series.push({ s: current.samples, cls: "current", v: pick(current.samples) });
  const tgt = targetInfo && targetInfo.s_bar ? {
    sBar: targetInfo.s_bar,
    v: q === "radius" ? targetInfo.radius : targetInfo.curvature,
  } : null;
  // y range: finite (uncapped) values of every series
  // y range: the curves' values between their 3rd and 97th percentiles (radii near the cap,
  // e.g. at natural ends where kappa -> 0, would flatten everything else), and the target.
  let lo = Infinity, hi = -Infinity;
  const ok = (v) => v !== null && Number.isFinite(v) && (q !== "radius" || Math.abs(v) < limit * 0.999);
  for (const se of series) {
    const vals = Array.from(se.v).filter(ok).sort((a, b) => a - b);
    if (!vals.length) continue;
    const a = vals[Math.floor(0.03 * (vals.length - 1))], b = vals[Math.ceil(0.97 * (vals.length - 1))];
    const w = b - a;
    lo = Math.min(lo, a - 0.25 * w); hi = Math.max(hi, b + 0.25 * w);
    if (q === "curvature") { lo = Math.min(lo, vals[0]); hi = Math.max(hi, vals[vals.length - 1]); }
  }
  if (tgt) for (const v of tgt.v) if (ok(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!(hi > lo)) { lo = (lo === Infinity ? 0 : lo) - 1; hi = lo + 2; }
  const pad = 0.08 * (hi - lo); lo -= pad; hi += pad;
  if (q === "curvature" || lo > 0) lo = Math.min(lo, 0);
  const L = current.samples.perimeter;
  const X = (sb) => ml + sb * (W - ml - mr);
  const Y = (v) => mt + (hi - Math.max(lo, Math.min(hi, v))) / (hi - lo) * (H - mt - mb);
  // axes and ticks
  el("rect", { x: ml, y: mt, width: W - ml - mr, height: H - mt - mb, fill: "#fbfbfd", stroke: "#e5e7eb" }, gsvg);
  // round tick values: steps of 1, 2 or 5 x 10^k, about five of them
  const step = niceStep(hi - lo, 5);
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
    const y = Y(v);
    el("line", { x1: ml, x2: W - mr, y1: y, y2: y, class: "grid" }, gsvg);
    el("text", { x: ml - 4, y: y + 4, "text-anchor": "end", class: "g-text" }, gsvg).textContent = tick(v, step);
  }
  const sstep = niceStep(L, 5);
  for (let v = 0; v <= L * (1 + 1e-9); v += sstep) {
    const x = X(v / L);
    el("line", { x1: x, x2: x, y1: mt, y2: H - mb, class: "grid" }, gsvg);
    el("text", { x, y: H - 10, "text-anchor": "middle", class: "g-text" }, gsvg).textContent = tick(v, sstep);
  }
  el("text", { x: W - mr - 4, y: mt + 12, "text-anchor": "end", class: "g-text" }, gsvg).textContent = `arc length s (perimeter ${fmt(L, 2)})`;
  if (lo < 0 && hi > 0) el("line", { x1: ml, x2: W - mr, y1: Y(0), y2: Y(0), class: "axis" }, gsvg);
  el("text", { x: ml + 4, y: mt + 12, class: "g-text" }, gsvg).textContent = q === "radius" ? "ρ" : "κ";
  const line = (sbArr, v, cls, n) => {
    let d = "";
    for (let i = 0; i < n; i++) {
      if (v[i] === null || !Number.isFinite(v[i])) continue;
      d += (d ? "L" : "M") + X(sbArr(i)).toFixed(1) + " " + Y(v[i]).toFixed(1);
    }
    el("path", { d, class: `g-line ${cls}`, id: `graph-${cls}` }, gsvg);
  };
  for (const se of series) line((i) => se.s.s[i] / se.s.perimeter, se.v, se.cls, se.s.m);
  if (tgt) line((i) => tgt.sBar[i], tgt.v, "target", tgt.sBar.length);
  const leg = [`<i style="background:var(--accent)"></i>${compare ? "modified" : "curve"}`];
  if (tgt) leg.push(`<i class="dashed" style="border-color:var(--target)"></i>target`);
  if (compare) leg.push(`<i style="background:var(--orig)"></i>original`);
  leg.push(`<i class="dot"></i>knots`);
  $("graph-legend").innerHTML = leg.join("");
  // knots on the current distribution
  const s = current.samples;
  for (const k of s.knots) {
    const sb = k.s / s.perimeter;
    const j = Math.min(s.m - 1, Math.max(0, Math.round(sb * (s.m - 1))));
    el("circle", { cx: X(sb), cy: Y(pick(s)[j]), r: 2.5, class: "g-knot" }, gsvg);
  }
}

// ------------------------------------------------------------------ report
function drawReport(rep) {
  const t = $("report-table");
  t.replaceChildren();
  const badge = $("report-system");
  const label = design.curveLabel || "modified curve";
  if (!rep && !compare) { badge.textContent = design.curve ? label : ""; badge.className = "badge"; return; }
  badge.textContent = rep ? rep.system : label;
  badge.className = rep ? `badge ${rep.system}` : "badge";
  rep = rep || {};
  const rows = !rep.system ? [] : [
    ["equations / unknowns", `${rep.n_equations ?? "–"} / ${rep.n_unknowns ?? "–"}`],
    ["rank", rep.rank ?? "–"],
    ["condition number", fmt(rep.condition, 1)],
    ["solution", rep.exact ? "exact" : "approximation"],
    ["passes", rep.passes_through ? "through" : "close"],
    ["max position error", fmt(rep.max_position_error, 6)],
    ["mean position error", fmt(rep.mean_position_error, 6)],
    ["max direction error (°)", fmt(rep.max_direction_error_deg, 4)],
    ["mean direction error (°)", fmt(rep.mean_direction_error_deg, 4)],
    ["perimeter", fmt(rep.perimeter, 6)],
  ];
  if (compare) {
    const r = compare.result;
    rows.push(["— modification —", r.cancelled ? "cancelled" : r.status],
      ["iterations", r.iterations],
      ["rms relative radius error", `${pct(r.original_error.rms_relative_error)} → ${pct(r.error.rms_relative_error)}`],
      ["max relative radius error", `${pct(r.original_error.max_relative_error)} → ${pct(r.error.max_relative_error)}`],
      ["max deviation from original", fmt(r.max_deviation, 4)],
      ["perimeter after", fmt(compare.modified.samples.perimeter, 6)]);
  }
  for (const [k, v] of rows) {
    const tr = document.createElement("tr");
    tr.innerHTML = `<td>${k}</td><td>${v}</td>`;
    t.appendChild(tr);
  }
}

function drawLiveSystem() {
  const { eq, unknowns, kind } = liveSystem();
  const b = $("system-live");
  b.textContent = `${kind}: ${eq} equations, ${unknowns} unknowns`;
  b.className = `badge ${kind}`;
}

// ------------------------------------------------------------------ targets
let analysisTimer = null, analysisSeq = 0;
function scheduleAnalysis() {
  // fs.analyze's fairness figures, once the curve has stopped changing for a moment
  clearTimeout(analysisTimer);
  analysisTimer = setTimeout(async () => {
    if (!current) return;
    const seq = ++analysisSeq;
    try {
      const out = await api("/api/analyze", { curve: current.doc, samples: 2 });
      if (seq === analysisSeq) drawAnalysis(out.analysis);
    } catch (e) { if (seq === analysisSeq) drawAnalysis(null); }
  }, 150);
}

function drawAnalysis(a) {
  const t = $("analysis-table");
  t.replaceChildren();
  if (!a) return;
  const rows = [
    ["curvature extrema", a.n_curvature_extrema],
    ["inflections", a.n_inflections],
    ["min |radius|", fmt(a.min_radius, 4)],
    ["curvature range", `${fmt(a.min_curvature, 4)} … ${fmt(a.max_curvature, 4)}`],
    ["∫ (dκ/ds)² ds", fmt(a.curvature_variation_energy, 6)],
  ];
  for (const [k, v] of rows) {
    const tr = document.createElement("tr");
    tr.innerHTML = `<td>${k}</td><td>${v ?? "–"}</td>`;
    t.appendChild(tr);
  }
}

let targetTimer = null;
function scheduleTargetRefresh() {
  scheduleAnalysis();
  drawReport(design.curve ? null : current && current.report);
  drawLiveSystem();
  if (compare) return;
  clearTimeout(targetTimer);
  targetTimer = setTimeout(refreshTarget, 60);
}

function targetRequest() {
  const t = design.target;
  if (!t || !current) return null;
  const body = { curve: current.doc, kind: t.kind, samples: 201 };
  if (t.kind === "polynomial") Object.assign(body, { coefficients: t.coefficients, space: t.space });
  if (t.kind === "smoothed") Object.assign(body, { window: t.window, iterations: t.iterations, space: t.space || "radius" });
  if (["arc", "clothoid", "log_aesthetic"].includes(t.kind)) body.params = t.params || {};
  return body;
}

let targetSeq = 0;
async function refreshTarget() {
  // Only the answer to the latest request is shown (a slider moves faster than the server).
  const seq = ++targetSeq;
  const body = targetRequest();
  if (!body) { targetInfo = null; showTargetError(); drawGraph(); return; }
  try {
    const out = await api("/api/target", body);
    if (seq !== targetSeq) return;
    targetInfo = out;
    showTargetError();
  } catch (e) {
    if (seq !== targetSeq) return;
    targetInfo = null;
    showTargetError(e.message);
  }
  drawGraph();
}

function showTargetError(msg) {
  const box = $("target-error");
  $("btn-modify").disabled = !(targetInfo && current) || !!fairJob;
  if (msg) { box.innerHTML = `<span style="color:#b91c1c">${msg}</span>`; return; }
  if (!targetInfo) { box.textContent = ""; return; }
  box.innerHTML = `radius error vs target: rms <b id="error-rms">${pct(targetInfo.rms_relative_error)}</b>, max <b id="error-max">${pct(targetInfo.max_relative_error)}</b>` +
    `<br>curvature error: rms <b id="error-k-rms">${pct(targetInfo.rms_curvature_error)}</b>, max <b>${pct(targetInfo.max_curvature_error)}</b>`;
}

async function fitTarget() {
  if (!current) return;
  const degree = +$("poly-degree").value, space = $("poly-space").value;
  try {
    const seq = ++targetSeq;
    const out = await api("/api/target", { curve: current.doc, kind: "polynomial_fit", degree, space, samples: 201 });
    if (seq !== targetSeq) return;
    pushHistory();
    design.target = { kind: "polynomial", coefficients: out.coefficients, space: out.space || space, degree };
    targetInfo = out;
    renderCoefficients();
    showTargetError();
    drawGraph();
  } catch (e) { showTargetError(e.message); }
}

function renderCoefficients() {
  const box = $("poly-coeffs");
  box.replaceChildren();
  const t = design.target;
  if (!t || t.kind !== "polynomial" || !t.coefficients) return;
  t.coefficients.forEach((c, i) => {
    const lab = document.createElement("span");
    lab.textContent = `${t.space === "curvature" ? "κ" : "ρ"} c${i}${i ? ` · s̄${i > 1 ? ["", "", "²", "³"][i] : ""}` : ""}`;
    const inp = document.createElement("input");
    inp.type = "number"; inp.step = "any"; inp.value = +c.toPrecision(8); inp.id = `coef-${i}`;
    inp.addEventListener("change", () => {
      const v = parseFloat(inp.value);
      if (!Number.isFinite(v)) { inp.value = t.coefficients[i]; return; }
      if (v === t.coefficients[i]) return;  // a repeated change event (e.g. on blur)
      pushHistory();
      t.coefficients[i] = v;
      refreshTarget();
    });
    box.append(lab, inp);
  });
}

const FAMILY_PARAMS = {
  arc: [["radius", "radius", null]],
  clothoid: [["curvature_start", "κ at start", null], ["curvature_end", "κ at end", null]],
  log_aesthetic: [["alpha", "α", 1], ["radius_start", "ρ at start", null], ["radius_end", "ρ at end", null]],
};

function renderFamily(kind) {
  const box = $("target-family");
  box.replaceChildren();
  const spec = FAMILY_PARAMS[kind];
  if (!spec) return;
  const t = design.target;
  for (const [name, label, def] of spec) {
    const lab = document.createElement("label");
    lab.textContent = label + " ";
    const inp = document.createElement("input");
    inp.type = "number"; inp.step = "any"; inp.id = `param-${name}`;
    let v = t.params[name];
    if (v === undefined) v = def ?? guessParam(name);
    t.params[name] = v;
    inp.value = +(+v).toPrecision(6);
    inp.addEventListener("change", () => {
      const x = parseFloat(inp.value);
      if (!Number.isFinite(x) || x === t.params[name]) return;
      pushHistory();
      t.params[name] = x;
      refreshTarget();
    });
    lab.appendChild(inp);
    box.appendChild(lab);
  }
}

function guessParam(name) {
  const s = current && current.samples;
  if (!s) return 1;
  const k0 = s.kappa[Math.round(s.m * 0.05)], k1 = s.kappa[Math.round(s.m * 0.95)];
  let mean = 0;
  for (let i = 0; i < s.m; i++) mean += s.kappa[i] / s.m;
  if (name === "radius") return mean !== 0 ? 1 / mean : 1;
  if (name === "curvature_start") return k0;
  if (name === "curvature_end") return k1;
  if (name === "radius_start") return k0 !== 0 ? 1 / k0 : 1;
  if (name === "radius_end") return k1 !== 0 ? 1 / k1 : 1;
  return 1;
}

function onTargetKind() {
  const kind = $("target-kind").value;
  $("target-poly").hidden = kind !== "polynomial_fit";
  $("target-smooth").hidden = kind !== "smoothed";
  $("target-family").hidden = !FAMILY_PARAMS[kind];
  pushHistory();
  if (kind === "none") design.target = null;
  else if (kind === "polynomial_fit") {
    design.target = null;  // set by "Fit target"
  } else if (kind === "smoothed") {
    design.target = { kind: "smoothed", window: +$("smooth-window").value, iterations: +$("smooth-iterations").value, space: $("smooth-space").value };
  } else {
    design.target = { kind, params: {} };
    renderFamily(kind);
  }
  renderCoefficients();
  refreshTarget();
}

// ------------------------------------------------------------------ modify (fairing)
async function modify() {
  if (!current || !targetInfo) return;
  const original = current;
  const body = {
    curve: current.doc, target: targetInfo.target, stream: true,
    max_iterations: Math.max(1, Math.min(1000, +$("fair-max-iter").value || 60)),
  };
  if ($("fair-ends").value) body.ends = $("fair-ends").value;
  const tol = parseFloat($("fair-tolerance").value);
  if (Number.isFinite(tol) && tol > 0) body.tolerance = tol;
  const controller = new AbortController();
  fairJob = { controller, id: null };
  $("btn-modify").disabled = true;
  $("btn-cancel").hidden = false;
  const prog = $("fair-progress");
  prog.hidden = false; prog.max = body.max_iterations; prog.value = 0;
  const log = $("fair-log");
  log.textContent = "starting…";
  let result = null, failure = null;
  try {
    const res = await fetch("/api/fair", {
      method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify(body), signal: controller.signal,
    });
    if (!res.ok) {
      let msg = `${res.status}`;
      try { msg = (await res.json()).detail || msg; } catch (e) { /* ignore */ }
      throw new Error(msg);
    }
    const reader = res.body.getReader();
    const dec = new TextDecoder();
    let buf = "";
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      buf += dec.decode(value, { stream: true });
      let cut;
      while ((cut = buf.indexOf("\n\n")) >= 0) {
        const chunk = buf.slice(0, cut); buf = buf.slice(cut + 2);
        const ev = /^event: (.*)$/m.exec(chunk), data = /^data: (.*)$/m.exec(chunk);
        if (!ev || !data) continue;
        const payload = JSON.parse(data[1]);
        if (ev[1] === "start") fairJob.id = payload.job;
        else if (ev[1] === "progress") {
          prog.value = payload.iteration ?? prog.value + 1;
          log.innerHTML = `iteration <b>${payload.iteration ?? "?"}</b> · cost ${fmt(payload.cost, 6)}` +
            (payload.rms_relative_error !== undefined ? ` · rms ${pct(payload.rms_relative_error)}` : "");
        } else if (ev[1] === "result") result = payload;
        else if (ev[1] === "error") failure = payload.detail;
      }
    }
  } catch (e) {
    failure = e.name === "AbortError" ? "cancelled" : e.message;
  }
  fairJob = null;
  $("btn-cancel").hidden = true;
  prog.hidden = true;
  if (!result) {
    log.innerHTML = `<span style="color:#b91c1c">${failure || "no result"}</span>`;
    showTargetError();
    return;
  }
  const c = makeCurve(result.curve);
  const modified = { doc: result.curve, c, report: null, samples: sample(c, stationCount(c)) };
  compare = { original, modified, result };
  current = modified;
  targetInfo = Object.assign({}, targetInfo, result.error);
  log.innerHTML = `${result.cancelled ? "cancelled" : result.status} after <b>${result.iterations}</b> iterations · ` +
    `rms ${pct(result.original_error.rms_relative_error)} → <b>${pct(result.error.rms_relative_error)}</b>` +
    (result.max_deviation !== null && result.max_deviation !== undefined ? ` · moved ≤ ${fmt(result.max_deviation, 3)}` : "");
  showTargetError();
  $("btn-accept").hidden = false; $("btn-revert").hidden = false;
  $("btn-modify").disabled = true;
  drawAll();
  drawReport(original.report);
  scheduleAnalysis();
}

function cancelFair() {
  if (!fairJob) return;
  if (fairJob.id) fetch(`/api/fair/${fairJob.id}/cancel`, { method: "POST" });
  else fairJob.controller.abort();
}

function endCompare(accept) {
  if (!compare) return;
  if (accept) {
    pushHistory();
    design.curve = compare.modified.doc;
    design.curveLabel = "modified curve";
    current = compare.modified;
  } else {
    current = compare.original;
  }
  compare = null;
  $("btn-accept").hidden = true; $("btn-revert").hidden = true;
  $("fair-log").textContent = accept ? "modified curve accepted (moving a point regenerates from the points)" : "reverted";
  drawAll();
  scheduleTargetRefresh();
}

// ------------------------------------------------------------------ editing interactions
let selected = null;
function svgPoint(ev) {
  const r = svg.getBoundingClientRect();
  return [ev.clientX - r.left, ev.clientY - r.top];
}

function estimateGradient(i) {
  // from the current curve when it has this knot, else a central difference of the points
  const P = design.points, m = P.length;
  if (current && !design.curve && current.c.breaks.length === m) {
    const d = evaluate(current.c, current.c.breaks[i], 1)[1];
    if (Number.isFinite(d[0])) return d;
  }
  const a = P[Math.max(0, i - 1)], b = P[Math.min(m - 1, i + 1)];
  const f = i === 0 || i === m - 1 ? 1 : 0.5;
  return [(b[0] - a[0]) * f, (b[1] - a[1]) * f];
}

function initGradients() {
  const idx = resolvedIndices();
  if (design.method === "gradients" && idx) design.grads = idx.map((i) => estimateGradient(i));
  if (design.method === "fit") design.fitGrads = design.points.map((_, i) => estimateGradient(i));
}

async function paperMagnitudes() {
  // keep each direction; |d_i| from the library's "paper" rule: one third of the distance
  // between the adjacent given points (§3.1), per unit of the chosen parametrization
  const idx = design.method === "fit" ? [] : resolvedIndices();
  if (!idx) return;
  let est;
  try {
    est = (await api("/api/gradients", {
      points: design.points, magnitude: "paper",
      parametrization: design.parametrization, closed: design.closed,
    })).gradients;
  } catch (e) {
    setStatus(e.message, true);
    return;
  }
  pushHistory();
  const list = design.method === "fit" ? design.points.map((_, i) => i) : idx;
  const store = design.method === "fit" ? design.fitGrads : design.grads;
  list.forEach((i, k) => {
    const g = store[k], n = Math.hypot(g[0], g[1]) || 1, len = Math.hypot(est[i][0], est[i][1]);
    store[k] = [(g[0] / n) * len, (g[1] / n) * len];
  });
  regenerate();
}

function leaveCompare() {
  // editing while original and modified are shown side by side drops the modification
  if (compare) endCompare(false);
}

function onPointerDown(ev) {
  if (ev.button !== 0) return;
  const t = ev.target;
  if (t.dataset && (t.dataset.index !== undefined || t.dataset.grad !== undefined)) leaveCompare();
  const [sx, sy] = svgPoint(ev);
  svg.setPointerCapture(ev.pointerId);
  if (t.dataset && t.dataset.index !== undefined) {
    pushHistory();
    selected = +t.dataset.index;
    dragging = { kind: "point", i: selected, moved: false };
    if (design.curve) { design.curve = null; }  // editing points regenerates from the points
  } else if (t.dataset && t.dataset.grad !== undefined) {
    pushHistory();
    dragging = { kind: "grad", k: +t.dataset.grad, moved: false };
  } else {
    dragging = { kind: "pan", sx, sy, cx: view.cx, cy: view.cy, moved: false };
  }
  ev.preventDefault();
}

function onPointerMove(ev) {
  if (!dragging) return;
  const [sx, sy] = svgPoint(ev);
  const [wx, wy] = toWorld(sx, sy);
  if (dragging.kind === "pan") {
    if (Math.hypot(sx - dragging.sx, sy - dragging.sy) > 3) dragging.moved = true;
    if (!dragging.moved) return;
    svg.classList.add("panning");
    view.cx = dragging.cx - (sx - dragging.sx) / view.scale;
    view.cy = dragging.cy + (sy - dragging.sy) / view.scale;
    drawAll();
    return;
  }
  dragging.moved = true;
  const seq = ++lastEventSeq;
  const name = `drag-${seq}`;
  performance.mark(name);
  dragMarks.push({ seq, name });
  if (dragging.kind === "point") {
    design.points[dragging.i] = [wx, wy];
  } else {
    const list = gradientList();
    const h = list.find((g) => g.k === dragging.k);
    if (!h) return;
    const [px, py] = design.points[h.i];
    const vec = [(wx - px) / HANDLE, (wy - py) / HANDLE];
    if (design.method === "fit") design.fitGrads[h.k] = vec; else design.grads[h.k] = vec;
  }
  drawPoints(); drawHandles();
  regenerate();
}

function onPointerUp(ev) {
  if (!dragging) return;
  const d = dragging;
  dragging = null;
  svg.classList.remove("panning");
  if (d.kind === "pan" && !d.moved) addPointAt(...svgPoint(ev));
  else if (d.kind !== "pan" && !d.moved) history.undo.pop(), updateUndoButtons(), drawPoints();
}

function addPointAt(sx, sy) {
  leaveCompare();
  const [wx, wy] = toWorld(sx, sy);
  pushHistory();
  design.curve = null;
  const P = design.points;
  let at = P.length;
  if (current && P.length >= 2 && current.c.breaks.length === P.length) {
    const near = nearestParam(current.c, wx, wy);
    const [nx, ny] = toScreen(near.x, near.y);
    if (Math.hypot(nx - sx, ny - sy) < 10) {
      // insert between the given points whose knots bracket the nearest curve point
      const br = current.c.breaks;
      let j = 0;
      while (j + 1 < br.length && br[j + 1] <= near.t) j++;
      at = Math.min(j + 1, P.length - 1);
    } else {
      const d0 = Math.hypot(P[0][0] - wx, P[0][1] - wy), d1 = Math.hypot(P[P.length - 1][0] - wx, P[P.length - 1][1] - wy);
      at = d0 < d1 ? 0 : P.length;
    }
  }
  P.splice(at, 0, [wx, wy]);
  if (design.method === "fit") design.fitGrads.splice(at, 0, estimateGradient(at));
  if (design.method === "gradients") initGradients();
  selected = at;
  drawLiveSystem();
  regenerate();
}

function deletePoint(i) {
  const min = design.method === "natural" ? 2 : design.method === "gradients" ? 4 : 1;
  if (design.points.length <= min) { setStatus(`the ${design.method} method needs at least ${min} points`, true); return; }
  leaveCompare();
  pushHistory();
  design.curve = null;
  design.points.splice(i, 1);
  if (design.method === "fit") design.fitGrads.splice(i, 1);
  if (design.method === "gradients") initGradients();
  selected = null;
  drawLiveSystem();
  regenerate();
}

svg.addEventListener("pointerdown", onPointerDown);
svg.addEventListener("pointermove", onPointerMove);
svg.addEventListener("pointerup", onPointerUp);
svg.addEventListener("contextmenu", (ev) => {
  ev.preventDefault();
  const t = ev.target;
  if (t.dataset && t.dataset.index !== undefined) deletePoint(+t.dataset.index);
});
svg.addEventListener("wheel", (ev) => {
  ev.preventDefault();
  const [sx, sy] = svgPoint(ev);
  const [wx, wy] = toWorld(sx, sy);
  view.scale *= Math.exp(-ev.deltaY * 0.0015);
  const [nx, ny] = toWorld(sx, sy);
  view.cx += wx - nx; view.cy += wy - ny;
  drawAll();
}, { passive: false });
window.addEventListener("keydown", (ev) => {
  if (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT") return;
  if ((ev.key === "Delete" || ev.key === "Backspace") && selected !== null) { deletePoint(selected); ev.preventDefault(); }
  if ((ev.ctrlKey || ev.metaKey) && ev.key.toLowerCase() === "z") { ev.shiftKey ? redo() : undo(); ev.preventDefault(); }
  if ((ev.ctrlKey || ev.metaKey) && ev.key.toLowerCase() === "y") { redo(); ev.preventDefault(); }
});
window.addEventListener("resize", () => { viewSize = null; drawAll(); });
// the graph's box changes when the panels beside it grow (report rows, legend)
let graphBox = "";
new ResizeObserver(() => {
  const r = gsvg.getBoundingClientRect(), key = `${r.width}x${r.height}`;
  if (key !== graphBox) { graphBox = key; drawGraph(); }
}).observe(gsvg);

// ------------------------------------------------------------------ controls
function syncControls() {
  document.querySelectorAll("input[name=method]").forEach((r) => { r.checked = r.value === design.method; });
  $("gradient-options").hidden = design.method === "natural";
  $("grad-indices-label").hidden = design.method !== "gradients";
  $("closed-label").hidden = design.method === "fit";
  $("parametrization").value = design.parametrization;
  $("closed").checked = design.closed;
  $("grad-indices").value = design.gradIndexSpec;
  const t = design.target;
  const kind = !t ? "none" : t.kind === "polynomial" ? "polynomial_fit" : t.kind;
  $("target-kind").value = kind;
  $("target-poly").hidden = kind !== "polynomial_fit";
  $("target-smooth").hidden = kind !== "smoothed";
  $("target-family").hidden = !FAMILY_PARAMS[kind];
  if (t && t.kind === "smoothed") {
    $("smooth-window").value = t.window; $("smooth-iterations").value = t.iterations;
    $("smooth-space").value = t.space || "radius";
    $("smooth-iterations-out").textContent = t.iterations;
  }
  if (t && FAMILY_PARAMS[t.kind]) renderFamily(t.kind);
  renderCoefficients();
  drawLiveSystem();
}

document.querySelectorAll("input[name=method]").forEach((r) => r.addEventListener("change", () => {
  leaveCompare();
  pushHistory();
  design.method = r.value;
  design.curve = null;
  if (design.method === "gradients" && !resolvedIndices()) design.gradIndexSpec = "0, 1, -2, -1";
  initGradients();
  syncControls();
  regenerate();
}));
$("grad-indices").addEventListener("change", () => {
  const old = design.gradIndexSpec;
  design.gradIndexSpec = $("grad-indices").value;
  if (!resolvedIndices()) { setStatus("gradient indices must be four distinct point indices, e.g. 0, 1, -2, -1", true); design.gradIndexSpec = old; $("grad-indices").value = old; return; }
  pushHistory();
  initGradients();
  regenerate();
});
$("btn-paper-magnitude").addEventListener("click", paperMagnitudes);
$("parametrization").addEventListener("change", () => {
  leaveCompare(); pushHistory(); design.curve = null;
  design.parametrization = $("parametrization").value;
  regenerate();
});
$("closed").addEventListener("change", () => {
  leaveCompare(); pushHistory(); design.curve = null;
  design.closed = $("closed").checked;
  drawLiveSystem();
  regenerate().then(() => { fitView(); });
});
for (const id of ["show-comb", "show-radius", "show-knots", "show-deriv", "show-polygon"]) $(id).addEventListener("change", drawAll);
for (const [id, out] of [["comb-scale", "comb-scale-out"], ["radius-scale", "radius-scale-out"]]) {
  $(id).addEventListener("input", () => { $(out).textContent = `${Math.pow(10, +$(id).value).toFixed(2)}×`; drawAll(); });
}
$("stations").addEventListener("input", () => {
  $("stations-out").textContent = $("stations").value;
  if (current) { current.samples = sample(current.c, stationCount(current.c)); drawAll(); }
});
$("graph-quantity").addEventListener("change", drawGraph);
$("target-kind").addEventListener("change", onTargetKind);
$("btn-fit-target").addEventListener("click", fitTarget);
$("smooth-window").addEventListener("change", () => { if (design.target && design.target.kind === "smoothed") { pushHistory(); design.target.window = +$("smooth-window").value; refreshTarget(); } });
$("smooth-space").addEventListener("change", () => { if (design.target && design.target.kind === "smoothed") { pushHistory(); design.target.space = $("smooth-space").value; refreshTarget(); } });
$("smooth-iterations").addEventListener("input", () => {
  $("smooth-iterations-out").textContent = $("smooth-iterations").value;
  if (design.target && design.target.kind === "smoothed") { design.target.iterations = +$("smooth-iterations").value; scheduleTargetRefresh(); }
});
$("btn-modify").addEventListener("click", modify);
$("btn-cancel").addEventListener("click", cancelFair);
$("btn-accept").addEventListener("click", () => endCompare(true));
$("btn-revert").addEventListener("click", () => endCompare(false));
$("btn-undo").addEventListener("click", undo);
$("btn-redo").addEventListener("click", redo);
$("btn-fit-view").addEventListener("click", fitView);
$("btn-example").addEventListener("click", () => { pushHistory(); loadExample(); });
$("btn-new").addEventListener("click", () => {
  pushHistory();
  Object.assign(design, { name: "untitled", points: [[0, 0], [10, 6], [20, 4]], method: "natural", target: null, curve: null, grads: [], fitGrads: [], closed: false, parametrization: "uniform" });
  loadDesign(clone(design));
});

function download(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

$("btn-export").addEventListener("click", async () => {
  if (!current) return;
  const format = $("export-format").value;
  try {
    const res = await fetch("/api/export", {
      method: "POST", headers: { "Content-Type": "application/json" },
      // an SVG carries the curvature comb when the comb is shown
      body: JSON.stringify({ curve: current.doc, format, comb: format === "svg" && $("show-comb").checked,
        filename: design.name.replace(/[^A-Za-z0-9_.\- ]/g, "_") || "curve" }),
    });
    if (!res.ok) throw new Error((await res.json()).detail || res.status);
    const cd = res.headers.get("Content-Disposition") || "";
    const name = (/filename="([^"]+)"/.exec(cd) || [])[1] || `curve.${format}`;
    download(await res.blob(), name);
    setStatus(`exported ${name}`);
  } catch (e) { setStatus(`export: ${e.message}`, true); }
});

$("btn-save").addEventListener("click", () => {
  const doc = Object.assign({ format: "fairspline.design", version: 1 }, clone(design));
  if (targetInfo && targetInfo.target) doc.target_document = targetInfo.target;
  download(new Blob([JSON.stringify(doc, null, 1)], { type: "application/json" }), "design.json");
});

$("file-design").addEventListener("change", async (ev) => {
  const f = ev.target.files[0];
  ev.target.value = "";
  if (!f) return;
  try {
    const doc = JSON.parse(await f.text());
    if (doc.format !== "fairspline.design") throw new Error(`format must be 'fairspline.design'; got ${JSON.stringify(doc.format)}`);
    pushHistory();
    loadDesign(doc);
  } catch (e) { setStatus(`load: ${e.message}`, true); }
});

$("file-import").addEventListener("change", async (ev) => {
  const f = ev.target.files[0];
  ev.target.value = "";
  if (!f) return;
  try {
    const bytes = new Uint8Array(await f.arrayBuffer());
    let bin = "";
    for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
    const out = await api("/api/import", { filename: f.name, content_base64: btoa(bin) });
    pushHistory();
    if (out.kind === "design") loadDesign(out.design);
    else if (out.kind === "points") {
      const hasAll = out.gradients && out.gradients.every((g) => g);
      loadDesign({ name: f.name, points: out.points, method: hasAll ? "fit" : "natural", fitGrads: hasAll ? out.gradients : [],
        closed: !!out.closed && !hasAll, target: null, curve: null });
    } else {
      const c = makeCurve(out.curve);
      const pts = c.breaks.map((t) => evaluate(c, t, 0)[0]);
      loadDesign({ name: f.name, points: pts, method: "natural", target: null, curve: out.curve, curveLabel: `imported ${f.name}` });
    }
    setStatus(`imported ${f.name}`);
  } catch (e) { setStatus(`import: ${e.message}`, true); }
});

// ------------------------------------------------------------------ loading
function loadDesign(doc) {
  design.name = doc.name || "untitled";
  design.points = doc.points.map((p) => [+p[0], +p[1]]);
  design.method = ["natural", "gradients", "fit"].includes(doc.method) ? doc.method : "natural";
  design.gradIndexSpec = doc.gradIndexSpec || "0, 1, -2, -1";
  design.parametrization = ["uniform", "chord", "centripetal"].includes(doc.parametrization) ? doc.parametrization : "uniform";
  design.closed = !!doc.closed;
  design.grads = doc.grads || [];
  design.fitGrads = doc.fitGrads || [];
  design.target = doc.target || null;
  design.curve = doc.curve || null;
  design.curveLabel = doc.curveLabel || (doc.curve ? "modified curve" : null);
  compare = null; current = null; targetInfo = null; selected = null; targetSeq++;
  showTargetError();
  $("btn-accept").hidden = true; $("btn-revert").hidden = true; $("fair-log").textContent = "";
  syncControls();
  const needs = (design.method === "gradients" && design.grads.length !== 4) ||
    (design.method === "fit" && design.fitGrads.length !== design.points.length);
  const afterFirst = async () => {
    if (needs) { initGradients(); await regenerate(); }
    fitView(); autoScales(); drawAll();
  };
  const method = design.method;
  if (needs) design.method = "natural";   // gradients start from the natural curve's derivatives
  regenerate().then(() => { design.method = method; afterFirst(); });
}

async function loadExample() {
  const res = await fetch("/api/example");
  const ex = await res.json();
  loadDesign({ name: ex.name, points: ex.points, method: ex.method || "natural", target: ex.target || null });
}

updateUndoButtons();
loadExample();

// exposed for the end-to-end tests and for poking at the editor from the console
window.fsEditor = {
  design, get current() { return current; }, get compare() { return compare; }, get target() { return targetInfo; },
  loadDesign, regenerate, fitView, autoScales, drawAll,
  idle: () => !inflight && !pending && !fairJob,
  screenOf: (x, y) => { const r = svg.getBoundingClientRect(); const [sx, sy] = toScreen(x, y); return [r.left + sx, r.top + sy]; },
};
