// fairspline editor: editing the design — adding, moving and deleting points, dragging
// gradient handles, panning and zooming, and the method / knots / closed controls.
import { api } from "/static/api.js";
import { evaluate, makeCurve, nearestParam } from "/static/curvemath.js";
import { leaveCompare, markFairStale } from "/static/fair.js";
import { confirmNow, markDragEvent, regenerate, showDesignCurve } from "/static/generation.js";
import { dropHistory, pushHistory, updateUndoButtons } from "/static/history.js";
import { drawLiveSystem, syncControls } from "/static/panels.js";
import { gradientList, resolvedIndices, state } from "/static/state.js";
import { $, fieldMessage, setStatus } from "/static/util.js";
import { HANDLE, drawAll, drawControlPoints, drawHandles, drawPoints, fitView, svg, svgPoint, toScreen, toWorld } from "/static/view.js";

// A dragged position, on the grid when "Snap to grid" is on (the grid the view draws).
function snapped(wx, wy) {
  if (!$("snap").checked || !state.view.grid) return [wx, wy];
  const g = state.view.grid;
  return [Math.round(wx / g) * g, Math.round(wy / g) * g];
}

// ------------------------------------------------------------------ gradients
function estimateGradient(i) {
  // from the current curve when it has this knot, else a central difference of the points
  const { current, design } = state;
  const P = design.points, m = P.length;
  if (current && !design.curve && current.c.breaks.length === m) {
    const d = evaluate(current.c, current.c.breaks[i], 1)[1];
    if (Number.isFinite(d[0])) return d;
  }
  const a = P[Math.max(0, i - 1)], b = P[Math.min(m - 1, i + 1)];
  const f = i === 0 || i === m - 1 ? 1 : 0.5;
  return b.map((v, j) => (v - a[j]) * f);  // [dx, dy] or, for a space design, [dx, dy, dz]
}

// Start the method's gradients from the current curve's derivatives.
export function initGradients() {
  const { design } = state;
  const idx = resolvedIndices();
  if (design.method === "gradients" && idx) design.grads = idx.map((i) => estimateGradient(i));
  if (design.method === "fit") design.fitGrads = design.points.map((_, i) => estimateGradient(i));
}

async function paperMagnitudes() {
  // keep each direction; |d_i| from the library's "paper" rule: one third of the distance
  // between the adjacent given points (§3.1), per unit of the chosen parametrization
  const { design } = state;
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
    // any dimension: a space design's gradients are [dx, dy, dz]
    const g = store[k], n = Math.hypot(...g) || 1, len = Math.hypot(...est[i]);
    store[k] = g.map((v) => (v / n) * len);
  });
  regenerate();
}

// ------------------------------------------------------------------ pointer
function onPointerDown(ev) {
  if (ev.button !== 0) return;
  const data = ev.target.dataset || {};
  if (data.index !== undefined || data.grad !== undefined || data.cp !== undefined) leaveCompare();
  const [sx, sy] = svgPoint(ev);
  svg.setPointerCapture(ev.pointerId);
  if (data.cp !== undefined) {
    pushHistory();
    state.selectedCp = +data.cp;
    state.dragging = { kind: "cp", i: state.selectedCp, moved: false };
    showNumeric();
  } else if (data.index !== undefined) {
    pushHistory();
    state.selected = +data.index;
    state.dragging = { kind: "point", i: state.selected, moved: false };
    state.design.curve = null;  // editing points regenerates from the points
  } else if (data.grad !== undefined) {
    pushHistory();
    state.dragging = { kind: "grad", k: +data.grad, moved: false };
  } else {
    state.dragging = { kind: "pan", sx, sy, cx: state.view.cx, cy: state.view.cy, moved: false };
  }
  ev.preventDefault();
}

function pan(d, sx, sy) {
  if (Math.hypot(sx - d.sx, sy - d.sy) > 3) d.moved = true;
  if (!d.moved) return;
  svg.classList.add("panning");
  state.view.cx = d.cx - (sx - d.sx) / state.view.scale;
  state.view.cy = d.cy + (sy - d.sy) / state.view.scale;
  drawAll();
}

function moveHandle(k, wx, wy) {
  const hd = gradientList().find((g) => g.k === k);
  if (!hd) return false;
  const [px, py] = state.design.points[hd.i];
  const vec = [(wx - px) / HANDLE, (wy - py) / HANDLE];
  if (state.design.method === "fit") state.design.fitGrads[hd.k] = vec; else state.design.grads[hd.k] = vec;
  return true;
}

function onPointerMove(ev) {
  const d = state.dragging;
  if (!d) return;
  const [sx, sy] = svgPoint(ev);
  if (d.kind === "pan") { pan(d, sx, sy); return; }
  const [wx, wy] = snapped(...toWorld(sx, sy));
  d.moved = true;
  markDragEvent();
  if (d.kind === "cp") { moveControlPoint(d.i, wx, wy); return; }
  if (d.kind === "point") state.design.points[d.i] = [wx, wy];
  else if (!moveHandle(d.k, wx, wy)) return;
  // solved in the page where it can be, and then drawn with the points and handles at once;
  // else the points move now and the curve follows the server's answer.  The numeric fields
  // come last: written before the redraw, they would force an extra layout in it.
  regenerate();
  if (state.generation.localWhy) { drawPoints(); drawHandles(); }
  showNumeric();
}

// Control-point mode: the accepted curve itself changes; it is sampled and drawn on the page
// (no server round trip), and the readouts of the fairing are marked out of date.
function moveControlPoint(i, x, y) {
  const { design } = state;
  const doc = Object.assign({}, design.curve, { control_points: design.curve.control_points.slice() });
  doc.control_points[i] = [x, y];
  design.curve = doc;
  showDesignCurve();  // before the panels' writes, which would force a layout in the redraw
  markFairStale();
  showNumeric();
}

// The numeric fields show the selected point (or control point) and, with a gradient method,
// its gradient.
export function showNumeric() {
  const { design } = state;
  const cp = design.curve ? state.selectedCp : null;
  const i = design.curve ? null : state.selected;
  const p = cp !== null && cp !== undefined ? design.curve.control_points[cp] : i !== null && i !== undefined ? design.points[i] : null;
  $("numeric").hidden = !p;
  if (p) {
    $("numeric-label").textContent = cp !== null && cp !== undefined ? `control point ${cp}` : `point ${i}`;
    if (document.activeElement !== $("num-x")) $("num-x").value = +p[0].toPrecision(10);
    if (document.activeElement !== $("num-y")) $("num-y").value = +p[1].toPrecision(10);
  }
  const g = i !== null && i !== undefined ? gradientList().find((q) => q.i === i) : null;
  $("numeric-grad").hidden = !(g && g.vec);
  if (g && g.vec) { $("num-gx").value = +g.vec[0].toPrecision(10); $("num-gy").value = +g.vec[1].toPrecision(10); }
}

// A typed coordinate: the selected point or control point moves exactly there.
function onNumeric(axis) {
  const el = $(axis === 0 ? "num-x" : "num-y");
  const v = Number(el.value.trim());
  if (el.value.trim() === "" || !Number.isFinite(v)) {
    fieldMessage(el, el.value.trim() === "" ? `${axis === 0 ? "x" : "y"} must be given` : `${axis === 0 ? "x" : "y"} must be a number; got “${el.value}”`);
    showNumeric();
    return;
  }
  fieldMessage(el, null);
  const { design } = state;
  if (design.curve && state.selectedCp !== null && state.selectedCp !== undefined) {
    pushHistory();
    const p = design.curve.control_points[state.selectedCp].slice();
    p[axis] = v;
    moveControlPoint(state.selectedCp, p[0], p[1]);
    return;
  }
  if (state.selected === null || design.curve) return;
  leaveCompare();
  pushHistory();
  design.points[state.selected][axis] = v;
  drawPoints();
  regenerate();
}

function onNumericGradient(axis) {
  const el = $(axis === 0 ? "num-gx" : "num-gy");
  const v = Number(el.value.trim());
  if (el.value.trim() === "" || !Number.isFinite(v)) { fieldMessage(el, `gradient ${axis === 0 ? "dx" : "dy"} must be a number; got “${el.value}”`); showNumeric(); return; }
  fieldMessage(el, null);
  const g = gradientList().find((q) => q.i === state.selected);
  if (!g) return;
  leaveCompare();
  pushHistory();
  const store = state.design.method === "fit" ? state.design.fitGrads : state.design.grads;
  store[g.k] = store[g.k].slice();
  store[g.k][axis] = v;
  drawHandles();
  regenerate();
}

// Point mode after fairing: points at the accepted curve's knots, with its derivatives there
// as gradients (§3.2 fit), become the design; the curve is re-fitted through them.
export function editPoints() {
  const { design } = state;
  if (!design.curve) return;
  leaveCompare();
  pushHistory();
  const c = makeCurve(design.curve);
  const at = c.breaks.map((t) => evaluate(c, t, 1));
  design.points = at.map((e) => e[0]);
  design.fitGrads = at.map((e) => e[1]);
  design.method = "fit";
  design.curve = null;
  design.curveLabel = null;
  state.selectedCp = null;
  markFairStale();
  syncControls();
  regenerate();
}

function onPointerUp(ev) {
  const d = state.dragging;
  if (!d) return;
  state.dragging = null;
  svg.classList.remove("panning");
  updateUndoButtons();  // skipped while the drag lasted (view.js drawAll)
  confirmNow();  // the server's answer for the page's last solve of the drag
  if (d.kind === "pan" && !d.moved) {
    if (state.design.curve) { state.selectedCp = null; showNumeric(); drawControlPoints(); } else addPointAt(...svgPoint(ev));
  } else if (d.kind !== "pan" && !d.moved) { dropHistory(); drawPoints(); drawControlPoints(); showNumeric(); }
}

// Where a click at screen (sx, sy) inserts a point: on the curve, between the given points
// whose knots bracket the nearest curve point; elsewhere, at the nearer end.
function insertionIndex(sx, sy, wx, wy) {
  const { current } = state, P = state.design.points;
  if (!(current && P.length >= 2 && current.c.breaks.length === P.length)) return P.length;
  const near = nearestParam(current.c, wx, wy);
  const [nx, ny] = toScreen(near.x, near.y);
  if (Math.hypot(nx - sx, ny - sy) < 10) {
    const br = current.c.breaks;
    let j = 0;
    while (j + 1 < br.length && br[j + 1] <= near.t) j++;
    return Math.min(j + 1, P.length - 1);
  }
  const d0 = Math.hypot(P[0][0] - wx, P[0][1] - wy), d1 = Math.hypot(P[P.length - 1][0] - wx, P[P.length - 1][1] - wy);
  return d0 < d1 ? 0 : P.length;
}

function addPointAt(sx, sy) {
  leaveCompare();
  const [wx, wy] = snapped(...toWorld(sx, sy));
  pushHistory();
  const { design } = state;
  design.curve = null;
  const at = insertionIndex(sx, sy, wx, wy);
  design.points.splice(at, 0, [wx, wy]);
  if (design.method === "fit") design.fitGrads.splice(at, 0, estimateGradient(at));
  if (design.method === "gradients") initGradients();
  state.selected = at;
  drawLiveSystem();
  showNumeric();
  regenerate();
}

export function deletePoint(i) {
  const { design } = state;
  const min = design.method === "natural" ? 2 : design.method === "gradients" ? 4 : 1;
  if (design.points.length <= min) { setStatus(`the ${design.method} method needs at least ${min} points`, true); return; }
  leaveCompare();
  pushHistory();
  design.curve = null;
  design.points.splice(i, 1);
  if (design.method === "fit") design.fitGrads.splice(i, 1);
  if (design.method === "gradients") initGradients();
  state.selected = null;
  drawLiveSystem();
  showNumeric();
  regenerate();
}

function onWheel(ev) {
  ev.preventDefault();
  const [sx, sy] = svgPoint(ev);
  const [wx, wy] = toWorld(sx, sy);
  state.view.scale *= Math.exp(-ev.deltaY * 0.0015);
  const [nx, ny] = toWorld(sx, sy);
  state.view.cx += wx - nx; state.view.cy += wy - ny;
  drawAll();
}

// ------------------------------------------------------------------ design controls
// An edit of a design setting: leaves any comparison, is undoable, regenerates from the points.
function editSetting(apply) {
  return () => {
    leaveCompare(); pushHistory(); state.design.curve = null;
    apply();
  };
}

function onMethod(r) {
  const { design } = state;
  leaveCompare();
  pushHistory();
  design.method = r.value;
  design.curve = null;
  if (design.method === "gradients" && !resolvedIndices()) design.gradIndexSpec = "0, 1, -2, -1";
  initGradients();
  syncControls();
  regenerate();
}

function onGradIndices() {
  const { design } = state;
  const old = design.gradIndexSpec;
  design.gradIndexSpec = $("grad-indices").value;
  if (!resolvedIndices()) {
    setStatus("gradient indices must be four distinct point indices, e.g. 0, 1, -2, -1", true);
    design.gradIndexSpec = old; $("grad-indices").value = old;
    return;
  }
  pushHistory();
  initGradients();
  regenerate();
}

export function wireEditing() {
  svg.addEventListener("pointerdown", onPointerDown);
  svg.addEventListener("pointermove", onPointerMove);
  svg.addEventListener("pointerup", onPointerUp);
  svg.addEventListener("contextmenu", (ev) => {
    ev.preventDefault();
    const data = ev.target.dataset;
    if (data && data.index !== undefined) deletePoint(+data.index);
  });
  svg.addEventListener("wheel", onWheel, { passive: false });
  document.querySelectorAll("input[name=method]").forEach((r) => r.addEventListener("change", () => onMethod(r)));
  $("grad-indices").addEventListener("change", onGradIndices);
  $("btn-paper-magnitude").addEventListener("click", paperMagnitudes);
  $("num-x").addEventListener("change", () => onNumeric(0));
  $("num-y").addEventListener("change", () => onNumeric(1));
  $("num-gx").addEventListener("change", () => onNumericGradient(0));
  $("num-gy").addEventListener("change", () => onNumericGradient(1));
  $("btn-edit-points").addEventListener("click", editPoints);
  $("parametrization").addEventListener("change", editSetting(() => {
    state.design.parametrization = $("parametrization").value;
    regenerate();
  }));
  $("closed").addEventListener("change", editSetting(() => {
    state.design.closed = $("closed").checked;
    drawLiveSystem();
    regenerate().then(() => { fitView(); });
  }));
}
