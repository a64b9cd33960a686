// fairspline editor: the curve of the design, from the server (interpolate, paper §3.1, or
// fit, §3.2), sampled on the page for the display.  Requests are coalesced while dragging.
import { api } from "/static/api.js";
import { makeCurve, sample } from "/static/curvemath.js";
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

// Solve the design on the server and show the answer.
export async function regenerate() {
  const { design } = state, g = state.generation;
  if (design.curve) { // an accepted, modified curve is shown as it is
    showWarnings([]);
    await showCurve(design.curve, state.current && state.current.report, g.lastEvent);
    return;
  }
  // Up to two requests in flight: a drag event need not wait for the previous answer, and
  // an answer older than one already shown is dropped.
  if (g.inflight >= 2) { g.pending = true; return; }
  if (design.points.length < (design.method === "fit" ? 1 : 2)) {
    state.current = null; drawAll(); return;
  }
  g.inflight++;
  const covers = g.lastEvent;
  const seq = ++g.seq;
  try {
    const [path, body] = requestBody();
    const t0 = performance.now();
    const out = await api(path, body);
    timing("request", performance.now() - t0);
    if (seq > g.applied) {
      g.applied = seq;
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
    if (g.pending) { g.pending = false; regenerate(); }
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
