// fairspline editor: the curve of the design, from the server (interpolate, paper §3.1, or
// fit, §3.2), sampled on the page for the display.  Requests are coalesced while dragging.
//
// Point mode solves the same system in the page first (interp.js) and shows that curve at
// once; the server's answer then confirms or replaces it: right away after an edit, and
// CONFIRM_MS after the last move of a drag (or at pointer up).  An answer to a request older
// than the curve shown is dropped, so a late server answer never replaces a newer local solve.
import { api } from "/static/api.js";
import { makeCurve, sample } from "/static/curvemath.js";
import { solveDesign } from "/static/interp.js";
import { scheduleTargetRefresh } from "/static/panels.js";
import { curveEntry, isSpace } from "/static/samples.js";
import { resolvedIndices, state, timing } from "/static/state.js";
import { setStatus } from "/static/util.js";
import { drawAll, showWarnings, stationCount } from "/static/view.js";

function requestBody() {
  const { design } = state;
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

// While dragging, the server confirms the page's curve this long after the last move.
export const CONFIRM_MS = 150;

// Solve the design and show it: in the page when it can (interp.js), then on the server.
// The promise settles once the server's answer is shown (at once while a drag defers it).
export async function regenerate() {
  const { design } = state, g = state.generation;
  if (design.curve) { // an accepted, modified curve is shown as it is
    showWarnings([]);
    await showCurve(design.curve, state.current && state.current.report, g.lastEvent);
    return;
  }
  if (design.points.length < (design.method === "fit" ? 1 : 2)) {
    state.current = null; drawAll(); return;
  }
  const t0 = performance.now();
  const local = solveDesign(design, design.method === "gradients" ? resolvedIndices() : null);
  if (!local.doc) {
    // the page does not reproduce this system (interp.js says why): the server's answer only
    g.localWhy = local.why;
    g.local = null;  // nothing of the page's to check against this answer
    return serverSolve();
  }
  g.localWhy = null;
  timing("solve", performance.now() - t0);
  g.applied = ++g.seq;
  // the report stays the last one the server gave until it confirms this curve
  showCurve(local.doc, state.current && state.current.report, g.lastEvent);
  g.local = local.doc;
  clearTimeout(g.confirmTimer);
  g.confirmTimer = null;
  if (state.dragging) { g.confirmTimer = setTimeout(confirmNow, CONFIRM_MS); return; }
  return serverSolve();
}

// At pointer up: the deferred confirmation now.
export function confirmNow() {
  const g = state.generation;
  if (g.confirmTimer === null) return;
  clearTimeout(g.confirmTimer);
  g.confirmTimer = null;
  serverSolve();
}

// Largest control-point difference between the page's solve and the server's, relative to the
// largest coordinate (the page's check on itself, state.metrics.localCheck).
function localCheck(local, doc) {
  const a = local.control_points, b = doc.control_points;
  if (a.length !== b.length || local.knots.length !== doc.knots.length) return Infinity;
  let diff = 0, size = 0;
  for (let i = 0; i < b.length; i++) {
    for (let j = 0; j < b[i].length; j++) {
      diff = Math.max(diff, Math.abs(a[i][j] - b[i][j]));
      size = Math.max(size, Math.abs(b[i][j]));
    }
  }
  return diff / (size || 1);
}

// The server's solve of the design (up to two requests in flight: a drag event need not wait
// for the previous answer, and an answer older than the curve shown is dropped).
async function serverSolve() {
  const { design } = state, g = state.generation;
  if (g.inflight >= 2) { g.pending = true; return; }
  g.inflight++;
  const covers = g.lastEvent;
  const seq = ++g.seq;
  const local = g.local;
  g.local = null;
  try {
    const [path, body] = requestBody();
    const t0 = performance.now();
    const out = await api(path, body);
    timing("request", performance.now() - t0);
    if (seq > g.applied) {
      g.applied = seq;
      if (local) {
        state.metrics.localCheck.push(localCheck(local, out.curve));
        if (state.metrics.localCheck.length > 500) state.metrics.localCheck.shift();
      }
      await showCurve(out.curve, out.report, covers);
      // the library's warnings about these points (e.g. uneven spacing for uniform knots): in
      // full on the curve view's warning line, counted on the status line
      const warnings = out.warnings || [];
      showWarnings(warnings);
      const warn = warnings.length ? ` · ${warnings.length} warning${warnings.length > 1 ? "s" : ""}` : "";
      setStatus(`${design.points.length} points · ${out.report.system}${warn}`);
    }
  } catch (e) {
    if (seq > g.applied) setStatus(e.message, true);
  } finally {
    g.inflight--;
    if (g.pending) { g.pending = false; serverSolve(); }
  }
}

// Show the design's own curve (accepted or imported, in control-point mode) as it is.
export function showDesignCurve() {
  showCurve(state.design.curve, null, state.generation.lastEvent);
}

// Make `doc` the current curve; `covers` is the last drag event its request reflects.  A space
// curve's stations come from the server (samples.js): a promise then; the latest curve wins.
let spaceShown = 0;
function showCurve(doc, report, covers) {
  if (isSpace(doc)) {
    const seq = ++spaceShown;
    return curveEntry(doc, report, stationCount).then((entry) => {
      if (seq !== spaceShown) return;
      state.current = entry;
      drawAll();
      finishMarks(covers);
      scheduleTargetRefresh();
    }, (e) => { if (seq === spaceShown) setStatus(e.message, true); });
  }
  spaceShown++;  // a planar curve shown after a space one: the space answer is no longer wanted
  const t0 = performance.now();
  const c = makeCurve(doc);
  state.current = { doc, c, report, samples: sample(c, stationCount(c)) };
  const t1 = performance.now();
  drawAll();
  timing("sample", t1 - t0);
  timing("draw", performance.now() - t1);
  finishMarks(covers);
  scheduleTargetRefresh();
}

// The time from a drag event to the comb redrawn after it: a performance mark at each pointer
// move (markDragEvent), measured at the frame after the redraw that reflects it.
export function markDragEvent() {
  const g = state.generation;
  const seq = ++g.lastEvent;
  const name = `drag-${seq}`;
  performance.mark(name);
  g.dragMarks.push({ seq, name });
}

function finishMarks(covers) {
  const marks = state.generation.dragMarks;
  const done = [];
  while (marks.length && marks[0].seq <= covers) done.push(marks.shift());
  if (!done.length) return;
  requestAnimationFrame(() => {
    for (const d of done) {
      try {
        const m = performance.measure("drag-to-comb", d.name);
        state.metrics.latency.push(m.duration);
      } catch (e) { /* mark cleared */ }
      performance.clearMarks(d.name);
    }
  });
}
