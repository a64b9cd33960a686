// fairspline editor: the curve view — world/screen transform and drawing of the curve, its
// curvature comb, radius plot, derivative vectors, control polygon, knots, points and handles.
// A space curve is shown in the 3D view instead (view3d.js), with the torsion graph beside.
import { guiWords } from "/static/api.js";
import { sample } from "/static/curvemath.js";
import { drawGraph, setCursor, stationAt } from "/static/graph.js";
import { drawGlyph, glyphBox } from "/static/glyph.js";
import { updateUndoButtons } from "/static/history.js";
import { isSpace, spaceSamples } from "/static/samples.js";
import { gradientList, state } from "/static/state.js";
import { $, fmt, h, svgEl, swatch } from "/static/util.js";
import { draw3d, fit3d } from "/static/view3d.js";

export const svg = $("curve-svg");
// handles show dR/dt / 3, like the inner control points of a cubic Bezier
export const HANDLE = 1 / 3;

// The library's warnings about the design's points, on a line at the top of the curve view
// (over the view, so the page does not reflow; two lines at most, the whole text its tooltip).
export function showWarnings(list) {
  const el = $("view-warning");
  el.hidden = !list.length;
  const said = list.map(guiWords);  // the library's words as the page's controls name them
  el.textContent = said.length ? `⚠ ${said.join(" · ")}` : "";
  el.title = said.join("\n");
}

// ------------------------------------------------------------------ transform
// The view size is read once per redraw: reading layout after each DOM write would force a
// synchronous re-layout per point (it made a redraw ~4x slower).
function size() {
  if (!state.view.size) { const r = svg.getBoundingClientRect(); state.view.size = [r.width, r.height]; }
  return state.view.size;
}
export function toScreen(x, y) {
  const [w, h] = size(), v = state.view;
  return [w / 2 + (x - v.cx) * v.scale, h / 2 - (y - v.cy) * v.scale];
}
export function toWorld(sx, sy) {
  const [w, h] = size(), v = state.view;
  return [v.cx + (sx - w / 2) / v.scale, v.cy - (sy - h / 2) / v.scale];
}
// Page (client) coordinates of the world point (x, y).
export function screenOf(x, y) {
  const r = svg.getBoundingClientRect();
  const [sx, sy] = toScreen(x, y);
  return [r.left + sx, r.top + sy];
}
// View coordinates of a pointer event.
export function svgPoint(ev) {
  const r = svg.getBoundingClientRect();
  return [ev.clientX - r.left, ev.clientY - r.top];
}

// Planar or space: the current curve (or, before it is solved, the design's points) decides
// which view shows; a space curve's graphs show kappa (not the radius) and tau.
function applyMode() {
  const { current, design } = state;
  const space = current ? isSpace(current.doc) : design.points.length > 0 && design.points[0].length === 3;
  // a space curve's kappa is unsigned and its radius says little more: its graph shows kappa,
  // and the planar curve after it the quantity chosen before
  const q = $("graph-quantity");
  if (space && !state.space) { state.quantityPlanar = q.value; if (q.value === "radius") q.value = "curvature"; }
  if (!space && state.space && state.quantityPlanar) { q.value = state.quantityPlanar; state.quantityPlanar = null; }
  state.space = space;
  document.body.classList.toggle("space", space);
  svg.toggleAttribute("hidden", space);  // an SVG element has no .hidden property
  $("view3d").hidden = !space;
  $("tau-view").hidden = !space;
  return space;
}

export function fitView() {
  state.graphZoom = null;  // the whole curve, and the whole of its graph
  if (applyMode()) { drawAll(); fit3d(); return; }
  const { current, view } = state;
  const pts = state.design.points.slice();
  if (current) for (let i = 0; i < current.samples.m; i += 4) pts.push([current.samples.x[i], current.samples.y[i]]);
  // a glyph is shown whole, at its real size: its bounds, baseline and advance width
  const box = glyphBox();
  if (box) { pts.length = 0; pts.push([box[0], box[1]], [box[2], box[3]]); }
  if (!pts.length) return;
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const [x, y] of pts) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
  const [w, h] = size();
  const dx = Math.max(x1 - x0, 1e-9), dy = Math.max(y1 - y0, 1e-9);
  // room on every side for the comb: its longest (clipped) teeth reach COMB_CLIP times the
  // reference tooth of 8 % of the view's smaller side (autoScales), i.e. 20 % of that side
  const m = !box && shown("show-comb") ? (COMB_CLIP * 0.08 + 0.01) * Math.min(w, h) : 0;
  view.scale = Math.min(0.62 * Math.min(w / dx, h / dy), Math.max(w - 2 * m, 0.3 * w) / dx, Math.max(h - 2 * m, 0.3 * h) / dy);
  view.cx = (x0 + x1) / 2; view.cy = (y0 + y1) / 2;
  drawAll();
}

// The share of the current curve's stations inside the view (1 before a curve is shown).
export function shareInView() {
  const { current } = state;
  if (!current || state.space) return 1;
  const s = current.samples, [w, h] = size();
  let inside = 0;
  for (let i = 0; i < s.m; i++) {
    const [sx, sy] = toScreen(s.x[i], s.y[i]);
    if (sx >= 0 && sx <= w && sy >= 0 && sy <= h) inside++;
  }
  return s.m ? inside / s.m : 1;
}

// The curvature that sets the comb scale: the 90th percentile of |κ| at the stations, so one
// spike (an airfoil's leading edge) cannot shrink the rest of the comb to nothing; the teeth
// beyond COMB_CLIP times it are clipped there and marked.  The largest |κ| is used only when
// the curvature is nearly constant (then the two agree anyway).
export const COMB_CLIP = 2.5;
export function combReference(kappa) {
  const a = Array.from(kappa, Math.abs).filter(Number.isFinite).sort((x, y) => x - y);
  if (!a.length) return 0;
  return a[Math.floor(0.9 * (a.length - 1))] || a[a.length - 1];
}

export function autoScales() {
  // comb: see combReference; radius plot: the 80th percentile radius 9 % of the view's
  // smaller side at 1x.  (The 3D view scales its combs itself.)
  if (!state.current || state.space) return;
  const [w, h] = size();
  const span = Math.min(w, h) / state.view.scale;
  const s = state.current.samples;
  const kref = combReference(s.kappa);
  const radii = [];
  for (let i = 0; i < s.m; i++) {
    if (Math.abs(s.radius[i]) < s.radiusLimit) radii.push(Math.abs(s.radius[i]));
  }
  // the radius grows without bound towards straight parts and natural ends: scale by the
  // 80th percentile so the bulk of the plot is readable
  radii.sort((a, b) => a - b);
  const rmax = radii.length ? radii[Math.floor(0.8 * (radii.length - 1))] : 0;
  // the reference tooth 8 % of the view's smaller side, the longest (clipped) 20 %
  state.scales.comb = kref > 0 ? (0.08 * span) / kref : 1;
  state.scales.combReference = kref;
  state.scales.radius = rmax > 0 ? (0.09 * span) / rmax : 1;
  state.scales.radiusCap = rmax > 0 ? 4 * rmax : Infinity;
}

// Stations of the display's sampling: the slider's count, at least 8 per span.
export function stationCount(c) {
  const want = +$("stations").value;
  return Math.max(want, Math.min(2000, 8 * (c.breaks.length - 1) + 1));
}

// ------------------------------------------------------------------ paths
function pathFromXY(xs, ys, n) {
  let d = "";
  for (let i = 0; i < n; i++) {
    const [sx, sy] = toScreen(xs[i], ys[i]);
    d += (i ? "L" : "M") + sx.toFixed(1) + " " + sy.toFixed(1);
  }
  return d;
}

function combPaths(s, scale, clipKappa = Infinity) {
  // teeth longer than clipKappa * scale are cut there; the cut teeth are the third path
  let teeth = "", env = "", clipped = "";
  for (let i = 0; i < s.m; i++) {
    const cut = Math.abs(s.kappa[i]) > clipKappa;
    const k = (cut ? Math.sign(s.kappa[i]) * clipKappa : s.kappa[i]) * scale;
    // outward: opposite to the centre of curvature (which lies along +n / kappa)
    const ex = s.x[i] - s.nx[i] * k, ey = s.y[i] - s.ny[i] * k;
    const [ax, ay] = toScreen(s.x[i], s.y[i]);
    const [bx, by] = toScreen(ex, ey);
    const seg = `M${ax.toFixed(1)} ${ay.toFixed(1)}L${bx.toFixed(1)} ${by.toFixed(1)}`;
    if (cut) clipped += seg; else teeth += seg;
    env += (i ? "L" : "M") + bx.toFixed(1) + " " + by.toFixed(1);
  }
  return [teeth, env, clipped];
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

const combScale = () => state.scales.comb * Math.pow(10, +$("comb-scale").value);
const radiusScale = () => state.scales.radius * Math.pow(10, +$("radius-scale").value);
const shown = (id) => $(id).checked;

// ------------------------------------------------------------------ drawing
function drawGrid() {
  const g = $("layer-grid");
  g.replaceChildren();
  const [w, h] = size();
  const target = 80 / state.view.scale;
  const step = Math.pow(10, Math.floor(Math.log10(target)));
  const st = [1, 2, 5, 10].map((f) => f * step).find((v) => v >= target) || step;
  state.view.grid = st;
  const [x0, y1] = toWorld(0, 0), [x1, y0] = toWorld(w, h);
  let d = "";
  for (let x = Math.ceil(x0 / st) * st; x <= x1; x += st) { const [sx] = toScreen(x, 0); d += `M${sx.toFixed(1)} 0V${h}`; }
  for (let y = Math.ceil(y0 / st) * st; y <= y1; y += st) { const [, sy] = toScreen(0, y); d += `M0 ${sy.toFixed(1)}H${w}`; }
  svgEl("path", { d, class: "grid" }, g);
}

const CURVE_PATHS = ["curve-path", "comb-path", "comb-envelope", "comb-clipped", "radius-path", "deriv-path", "polygon-path"];
const combClip = () => (state.scales.combReference > 0 ? COMB_CLIP * state.scales.combReference * Math.pow(10, -Math.min(0, +$("comb-scale").value)) : Infinity);

function drawCurve(s) {
  if (!s) { for (const id of CURVE_PATHS) $(id).setAttribute("d", ""); return; }
  const cap = state.scales.radiusCap;
  $("curve-path").setAttribute("d", pathFromXY(s.x, s.y, s.m));
  $("curve-path").classList.toggle("modified", !!state.compare || !!state.design.curve);
  const [teeth, env, clipped] = shown("show-comb") ? combPaths(s, combScale(), combClip()) : ["", "", ""];
  $("comb-path").setAttribute("d", teeth);
  $("comb-envelope").setAttribute("d", env);
  $("comb-clipped").setAttribute("d", clipped);
  state.scales.clippedTeeth = clipped ? clipped.split("M").length - 1 : 0;
  $("radius-path").setAttribute("d", shown("show-radius") ? linesAlongNormal(s, s.radius.map((r) => Math.max(-cap, Math.min(cap, r))), radiusScale(), 1) : "");
  $("deriv-path").setAttribute("d", shown("show-deriv") ? linesAlongNormal(s, s.speed, 0.5, Math.max(1, Math.round(s.m / 120)), true) : "");
  const cp = state.current.doc.control_points;
  $("polygon-path").setAttribute("d", shown("show-polygon") ? pathFromXY(cp.map((q) => q[0]), cp.map((q) => q[1]), cp.length) : "");
}

function drawOriginal() {
  // the original curve while comparing
  const go = $("layer-original");
  go.replaceChildren();
  if (!state.compare) return;
  const o = state.compare.original.samples;
  svgEl("path", { d: pathFromXY(o.x, o.y, o.m), class: "orig-curve" }, go);
  if (shown("show-comb")) svgEl("path", { d: combPaths(o, combScale(), combClip())[1], class: "orig-comb" }, go);
}

// Distance of each station of `s` from the polyline through the stations of `o` (the original).
function distancesTo(s, o) {
  const d = new Float64Array(s.m);
  for (let i = 0; i < s.m; i++) {
    let best = Infinity;
    for (let j = 0; j + 1 < o.m; j++) {
      const ax = o.x[j], ay = o.y[j], bx = o.x[j + 1] - ax, by = o.y[j + 1] - ay;
      const L = bx * bx + by * by;
      let u = L > 0 ? ((s.x[i] - ax) * bx + (s.y[i] - ay) * by) / L : 0;
      u = Math.max(0, Math.min(1, u));
      const dx = s.x[i] - ax - u * bx, dy = s.y[i] - ay - u * by;
      best = Math.min(best, dx * dx + dy * dy);
    }
    d[i] = Math.sqrt(best);
  }
  return d;
}

// green (no distance) through amber to red (the tolerance, or the largest distance)
function deviationColour(f) {
  const x = Math.max(0, Math.min(1, f));
  const hue = 130 * (1 - x);
  return `hsl(${hue.toFixed(0)} 80% 42%)`;
}

// While comparing: the modified curve coloured by its distance from the original, and the
// tolerance band (the original offset by ± tolerance) when a tolerance was given.
function drawDeviation() {
  const g = $("layer-deviation");
  g.replaceChildren();
  const cmp = state.compare;
  if (!cmp) return;
  const s = cmp.modified.samples, o = cmp.original.samples;
  if (!cmp.distances) cmp.distances = distancesTo(s, o);
  const d = cmp.distances;
  const tol = cmp.tolerance;
  if (tol) {
    let up = "", down = "";
    for (let i = 0; i < o.m; i++) {
      const [ax, ay] = toScreen(o.x[i] + o.nx[i] * tol, o.y[i] + o.ny[i] * tol);
      const [bx, by] = toScreen(o.x[o.m - 1 - i] - o.nx[o.m - 1 - i] * tol, o.y[o.m - 1 - i] - o.ny[o.m - 1 - i] * tol);
      up += (i ? "L" : "M") + ax.toFixed(1) + " " + ay.toFixed(1);
      down += "L" + bx.toFixed(1) + " " + by.toFixed(1);
    }
    svgEl("path", { d: up + down + "Z", class: "dev-band", id: "deviation-band" }, g);
  }
  let dmax = 0;
  for (let i = 0; i < s.m; i++) dmax = Math.max(dmax, d[i]);
  const ref = tol || dmax || 1;
  // one path per run of stations in the same colour band (12 bands)
  let band = -1, path = "", last = null;
  const flush = () => { if (path) svgEl("path", { d: path, class: "dev-seg", stroke: deviationColour((band + 0.5) / 12), "data-band": band }, g); };
  for (let i = 0; i < s.m; i++) {
    const b = Math.min(11, Math.floor((12 * d[i]) / ref));
    const [x, y] = toScreen(s.x[i], s.y[i]);
    const p = `${x.toFixed(1)} ${y.toFixed(1)}`;
    if (b !== band) { flush(); band = b; path = last ? `M${last}L${p}` : `M${p}`; } else path += `L${p}`;
    last = p;
  }
  flush();
}

function drawKnots(s) {
  const gk = $("layer-knots");
  if (!s || !shown("show-knots")) { gk.replaceChildren(); return; }
  marksAt(gk, s.knots.map((k) => {
    const [sx, sy] = toScreen(k.x, k.y);
    return { cx: sx.toFixed(1), cy: sy.toFixed(1), r: 2.6, class: "knot" };
  }));
}

let graphPending = false;
function graphAfterFrame() {
  if (graphPending) return;
  graphPending = true;
  requestAnimationFrame(() => setTimeout(() => { graphPending = false; drawGraph(); }, 0));
}

export function drawAll() {
  if (applyMode()) { draw3d(); drawGraph(); drawLegend3d(); return; }
  state.view.size = null;
  size();
  // first: its size is read before this view's changes would force a layout.  While a point or
  // control point is dragged the graph is drawn just after the frame that shows the moved curve
  // and its comb (the view under the pointer follows at once, the graph one frame later)
  if (state.dragging) graphAfterFrame(); else drawGraph();
  drawGrid();
  drawGlyph();
  const s = state.current && state.current.samples;
  drawCurve(s);
  drawOriginal();
  drawDeviation();
  drawKnots(s);
  drawHandles();
  drawPoints();
  drawControlPoints();
  drawMode();
  drawCurveCursor();
  drawLegend();
  // the design shown may now equal a snapshot: then that step is none (compared as JSON: not on
  // every move of a drag, whose end updates them)
  if (!state.dragging) updateUndoButtons();
}

// The graph's cursor on the curve: the point at the s̄ the graph is hovered at (or the curve
// point nearest the pointer in this view), its normal marked across the curve.
export function drawCurveCursor() {
  const g = $("layer-cursor");
  g.replaceChildren();
  const cur = state.cursor, cs = state.current && state.current.samples;
  if (!cur || !cs || state.space) return;
  const j = stationAt(cs, cur.sBar);
  const [sx, sy] = toScreen(cs.x[j], cs.y[j]);
  const nx = cs.nx[j], ny = -cs.ny[j];  // screen y points down
  svgEl("line", { x1: (sx - 14 * nx).toFixed(1), y1: (sy - 14 * ny).toFixed(1), x2: (sx + 14 * nx).toFixed(1), y2: (sy + 14 * ny).toFixed(1), class: "cursor-tick" }, g);
  svgEl("circle", { cx: sx.toFixed(1), cy: sy.toFixed(1), r: 5, class: "cursor-mark", id: "curve-cursor", "data-station": j }, g);
}

// Hovering the curve view: the curve point nearest the pointer (within 12 px) is the graph's
// cursor, and a given point near the pointer is drawn in full even where markers are thinned.
function onHover(ev) {
  if (state.dragging || state.space) return;
  const r = svg.getBoundingClientRect(), px = ev.clientX - r.left, py = ev.clientY - r.top;
  const cs = state.current && state.current.samples;
  let best = 144, at = null;
  if (cs) for (let i = 0; i < cs.m; i++) {
    const [sx, sy] = toScreen(cs.x[i], cs.y[i]);
    const d = (sx - px) ** 2 + (sy - py) ** 2;
    if (d < best) { best = d; at = cs.s[i] / cs.perimeter; }
  }
  if (at !== null || (state.cursor && state.cursor.from === "curve")) { setCursor(at); if (state.cursor) state.cursor.from = "curve"; }
  let near = null, nd = 100;
  if (!state.design.curve) state.design.points.forEach(([x, y], i) => {
    const [sx, sy] = toScreen(x, y);
    const d = (sx - px) ** 2 + (sy - py) ** 2;
    if (d < nd) { nd = d; near = i; }
  });
  if (near !== state.hoverPoint) { state.hoverPoint = near; drawPoints(); }
}

// Which editing mode is on: the design's points, or the control points of its curve.
function drawMode() {
  const { design } = state;
  const on = !!design.curve && !state.compare;
  $("edit-mode").hidden = !on;
  $("edit-mode-text").textContent = on ? `Control-point mode: ${design.curveLabel || "curve"}` : "";
}

// An accepted (or imported) curve is the design: its control points are what one drags.
export function drawControlPoints() {
  const g = $("layer-cps");
  const { design } = state;
  if (!design.curve || state.compare) { g.replaceChildren(); return; }
  // a glyph's run has many control points close together: smaller marks keep its curve visible
  const r = state.glyph ? 2.5 : 4;
  marksAt(g, design.curve.control_points.map(([x, y], i) => {
    const [sx, sy] = toScreen(x, y);
    return { x: (sx - r).toFixed(1), y: (sy - r).toFixed(1), width: 2 * r, height: 2 * r, class: state.selectedCp === i ? "cp selected" : "cp", "data-cp": i };
  }), "rect");
}

// The marks (`tag` elements) of layer g at `list` ([attrs, ...]): kept and changed only where an
// attribute differs when their number is the same (a drag moves one point, one knot or one
// control point), else rebuilt.
function marksAt(g, list, tag = "circle") {
  if (g.childElementCount !== list.length) {
    g.replaceChildren();
    for (const a of list) svgEl(tag, a, g);
    return;
  }
  const kids = g.children;
  for (let i = 0; i < list.length; i++) {
    const e = kids[i], a = list[i];
    for (const k in a) { const v = String(a[k]); if (e.getAttribute(k) !== v) e.setAttribute(k, v); }
  }
}

export function drawPoints() {
  const g = $("layer-points");
  // in control-point mode the given points no longer describe the curve
  if (state.design.curve) { g.replaceChildren(); return; }
  const scr = state.design.points.map(([x, y]) => toScreen(x, y));
  const { every, r, gap } = markerSpacing(scr);
  const n = scr.length;
  const marks = [], top = [];
  scr.forEach(([sx, sy], i) => {
    // crowded points: every k-th (and the ends) as a small mark, the selected and hovered in
    // full; the others are unpainted circles, still there to be grabbed (and then shown)
    const full = state.selected === i || state.hoverPoint === i;
    const ghost = !full && i % every && i !== n - 1;
    let cls = ghost ? "point ghost" : every > 1 ? "point thin" : "point";
    if (state.selected === i) cls += " selected";
    if (state.hoverPoint === i) cls += " hover";
    const a = { cx: sx.toFixed(1), cy: sy.toFixed(1), r: full ? Math.max(r, 5) : ghost ? Math.max(2.5, Math.min(5, gap / 2)) : r, class: cls, "data-index": i };
    (full ? top : marks).push(a);
  });
  // the full ones last, over their neighbours' (unpainted) circles.  A drag's redraw keeps the
  // circles and changes only what moved (marksAt: the order, and so each circle's point, stays
  // the same while dragging); otherwise they are drawn anew, so that a circle under the pointer
  // keeps its point when the hovered one moves to the top
  const list = marks.concat(top);
  if (state.dragging) { marksAt(g, list); return; }
  g.replaceChildren();
  for (const a of list) svgEl("circle", a, g);
}

// How the given points are marked: all of them at a radius following their median spacing on
// screen while they are at least MARK_GAP px apart; closer, a small mark on every k-th so the
// marks stay MARK_GAP apart and the curve between them stays visible (zoom in to see them all).
export const MARK_GAP = 22;
export function markerSpacing(scr) {
  const gaps = scr.slice(1).map((p, i) => Math.hypot(p[0] - scr[i][0], p[1] - scr[i][1])).sort((a, b) => a - b);
  const gap = gaps.length ? gaps[gaps.length >> 1] : 100;
  if (gap >= MARK_GAP) return { every: 1, r: Math.max(3.5, Math.min(5.5, gap / 4)), gap };
  return { every: Math.ceil(MARK_GAP / Math.max(gap, 1e-9)), r: 2.5, gap };
}

export function drawHandles() {
  const g = $("layer-handles");
  g.replaceChildren();
  for (const { i, k, vec } of gradientList()) {
    if (!vec) continue;
    const [px, py] = state.design.points[i];
    const [ax, ay] = toScreen(px, py);
    const [bx, by] = toScreen(px + vec[0] * HANDLE, py + vec[1] * HANDLE);
    svgEl("line", { x1: ax, y1: ay, x2: bx, y2: by, class: "handle-line" }, g);
    svgEl("circle", { cx: bx.toFixed(1), cy: by.toFixed(1), r: 5, class: "handle", "data-grad": k }, g);
  }
}

function drawLegend() {
  const cap = state.scales.radiusCap;
  const parts = [swatch("background:var(--curve)"), "curve"];
  if (shown("show-comb")) parts.push(swatch("background:var(--comb)"), "curvature comb");
  if (shown("show-radius")) parts.push(swatch("background:var(--radius)"), `radius${Number.isFinite(cap) ? ` (shown up to ${fmt(cap, 1)})` : ""}`);
  if (shown("show-deriv")) parts.push(swatch("background:var(--deriv)"), "|R′|");
  if (state.compare) parts.push(swatch("background:var(--orig)"), "original");
  if (shown("show-comb") && state.scales.clippedTeeth) parts.push(swatch("background:#dc2626"), h("span", { id: "legend-clipped" }, `${state.scales.clippedTeeth} teeth clipped`));
  if (state.compare) {
    const r = state.compare.result;
    parts.push(swatch("background:linear-gradient(90deg,hsl(130 80% 42%),hsl(0 80% 42%))"), "distance from original",
      state.compare.tolerance ? ` (band ± ${fmt(state.compare.tolerance, 3)})` : "", "\u00a0 max ", h("b", { id: "deviation-max" }, fmt(r.max_deviation, 4)));
  }
  if (state.current) {
    const b = document.createElement("b");
    b.textContent = fmt(state.current.samples.perimeter, 3);
    parts.push("\u00a0 perimeter ", b);
  }
  $("curve-legend").replaceChildren(...parts);
}

function drawLegend3d() {
  const parts = [swatch("background:var(--curve)"), "curve"];
  if (shown("show-comb")) parts.push(swatch("background:var(--comb)"), "curvature comb (along −N)");
  if (shown("show-torsion")) parts.push(swatch("background:var(--radius)"), "torsion comb (along B)");
  if (state.compare) parts.push(swatch("background:var(--orig)"), "original");
  if (state.current) parts.push("\u00a0 perimeter ", h("b", {}, fmt(state.current.samples.perimeter, 3)));
  parts.push("\u00a0 · drag: orbit, right-drag: pan, wheel: zoom");
  $("curve-legend").replaceChildren(...parts);
}

// Display controls: toggles, scales and the number of stations redraw the view.
export function wireView() {
  for (const id of ["show-comb", "show-torsion", "show-radius", "show-knots", "show-deriv", "show-polygon"]) $(id).addEventListener("change", drawAll);
  for (const [id, out] of [["comb-scale", "comb-scale-out"], ["radius-scale", "radius-scale-out"]]) {
    $(id).addEventListener("input", () => { $(out).textContent = `${Math.pow(10, +$(id).value).toFixed(2)}×`; drawAll(); });
  }
  $("stations").addEventListener("input", () => {
    $("stations-out").textContent = $("stations").value;
    const { current } = state;
    if (current && isSpace(current.doc)) {
      spaceSamples(current.doc, stationCount(current.c)).then((s) => { if (state.current === current) { current.samples = s; drawAll(); } });
    } else if (current) { current.samples = sample(current.c, stationCount(current.c)); drawAll(); }
  });
  $("btn-fit-view").addEventListener("click", fitView);
  svg.addEventListener("pointermove", onHover);
  svg.addEventListener("pointerleave", () => {
    if (state.cursor && state.cursor.from === "curve") setCursor(null);
    if (state.hoverPoint !== null && !state.dragging) { state.hoverPoint = null; drawPoints(); }
  });
  // the view's box changes with the page around it (the panels, the toolbar): redraw then
  new ResizeObserver(() => {
    const r = svg.getBoundingClientRect(), [w, h] = state.view.size || [0, 0];
    if (r.width && r.height && (r.width !== w || r.height !== h)) drawAll();
  }).observe(svg);
  window.addEventListener("resize", () => { state.view.size = null; drawAll(); });
}
