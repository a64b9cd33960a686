// fairspline editor: the one object holding the editor's state, and what follows from it directly.
//
// Every module reads and writes this object; no module keeps mutable state of its own.  The
// design is what undo, redo and "Save design" capture; the rest is derived or transient.

export const state = {
  design: {
    name: "untitled",
    points: [],            // [[x, y], ...] the paper's P
    method: "natural",     // natural | gradients | fit
    gradIndexSpec: "0, 1, -2, -1",
    parametrization: "chord",  // chord (the default) | uniform (the paper) | centripetal
    closed: false,
    grads: [],             // gradients method: 4 vectors, aligned with the resolved indices
    fitGrads: [],          // fit method: one vector per point
    target: null,          // {kind, options...}
    torsion: null,         // space curves: null (free) | {kind: "samples", s, values} | {kind: "planar"}
    curve: null,           // accepted free curve (after Modify + Accept, or imported), else null
    curveLabel: null,      // what the report calls that curve
  },
  current: null,           // {doc, c (curvemath), report, samples}
  compare: null,           // {original, modified, result} while a modification is shown
  targetInfo: null,        // response of /api/target for the current curve
  view: { cx: 0, cy: 0, scale: 1, size: null },  // world centre, pixels per unit, cached [w, h]
  scales: { comb: 1, radius: 1, radiusCap: Infinity },  // display scales at 1x; radius plot cap
  history: { undo: [], redo: [] },
  selected: null,          // index of the selected point
  selectedCp: null,        // index of the selected control point (control-point mode)
  dragging: null,          // {kind: "point" | "grad" | "pan", ...} during a pointer drag
  fairJob: null,           // {controller, id} while a modification runs
  // curve requests: at most two in flight, answers older than the curve shown are dropped;
  // local: the page's last solve (interp.js) awaiting the server's, confirmTimer: that request
  // deferred during a drag, localWhy: why the page left the last design to the server
  generation: { inflight: 0, pending: false, seq: 0, applied: 0, lastEvent: 0, dragMarks: [], local: null, confirmTimer: null, localWhy: null },
  // target and analysis requests: only the latest answer is shown
  requests: { target: 0, targetTimer: null, analysis: 0, analysisTimer: null, lcg: 0, lcgTimer: null },
  lcg: null,               // {doc, tdoc, data}: /api/lcg's answer for that curve and target document
  graphBox: "",            // the distribution graph's last size ("WxH"), to redraw on change
  // drag-to-redrawn-comb durations and the parts of one redraw (ms), the last 500 of each;
  // localCheck: the page's solve against the server's (largest relative control-point difference)
  metrics: { latency: [], timings: { request: [], solve: [], sample: [], draw: [] }, localCheck: [], graphEdit: [] },
  graphEdit: null,         // {k, original, base, hs, q, moved} while target handles on the graph are being dragged
  toleranceSize: null,     // the size of curve the tolerance field's value is meant for (fair.js)
  font: null,              // {filename, content (base64), kind, upm, glyphs} of the open font (glyph.js)
  glyph: null,             // {name, info, runs: [{kind, contour, closed, doc, points}], active} of the open glyph
  reach: null,             // {worst, at}: the largest relative curvature gap to the target, where
  sampling: 0,             // space-curve samples requested from the server and not yet answered
  cursor: null,            // {sBar, from}: the arc-length position the graph and the curve view mark
  graphZoom: null,         // {q, lo, hi, s0, s1}: the distribution graph's zoomed ranges, else null (all)
  hoverPoint: null,        // index of the given point under the pointer (drawn in full when marks thin out)
  space: false,            // the current curve is a space curve: the 3D view and the torsion graph show
  view3d: null,            // the 3D view (view3d.js): {renderer, camera, controls, ...} once opened
};

// True when no curve request is in flight or queued and no modification runs.
export function idle() {
  const g = state.generation;
  return !g.inflight && !g.pending && g.confirmTimer === null && !state.fairJob && !state.sampling && !(state.view3d && state.view3d.loading);
}

export function timing(kind, ms) {
  const list = state.metrics.timings[kind];
  list.push(ms);
  if (list.length > 500) list.shift();
}

// The four gradient indices of the "gradients" method (negative counts from the end), or null.
export function resolvedIndices() {
  const { design } = state;
  const m = design.points.length;
  const parts = design.gradIndexSpec.split(/[\s,;]+/).filter(Boolean).map(Number);
  if (parts.length !== 4 || parts.some((v) => !Number.isInteger(v))) return null;
  const idx = parts.map((v) => (v < 0 ? m + v : v));
  if (idx.some((v) => v < 0 || v >= m) || new Set(idx).size !== 4) return null;
  return idx;
}

// Equations and unknowns of the design's linear system (paper Table 1).
export function liveSystem() {
  const { design } = state;
  const m = design.points.length;
  let unknowns = m + 4;
  let eq = m + 4;
  if (design.method === "fit") eq = 2 * m;
  if (design.closed && design.method === "natural") { eq = m; unknowns = m; }  // periodic: no end conditions
  const kind = eq === unknowns ? "determined" : eq < unknowns ? "underdetermined" : "overdetermined";
  return { eq, unknowns, kind };
}

// [{i, k, vec}] of the gradient handles shown for the current method.
export function gradientList() {
  const { design } = state;
  if (design.method === "gradients") {
    const idx = resolvedIndices();
    if (!idx) return [];
    return idx.map((i, k) => ({ i, k, vec: design.grads[k] }));
  }
  if (design.method === "fit") return design.points.map((_, i) => ({ i, k: i, vec: design.fitGrads[i] }));
  return [];
}
