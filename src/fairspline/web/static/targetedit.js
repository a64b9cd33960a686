// fairspline editor: the distribution graph as an editor.  Handles on the target let the
// designer bend the distribution: each handle is a station of a free-form target
// (targets.from_samples, linear in s̄ between the handles).  Every change warm-starts a fair
// from the curve shown, with the ends and the deviation tolerance of the panel, streams it,
// and cancels the run before it — the curve follows the graph.
import { streamEvents } from "/static/api.js";
import { makeCurve, sample } from "/static/curvemath.js";
import { markFairStale, showResult } from "/static/fair.js";
import { isSpace, spaceSamples } from "/static/samples.js";
import { pushHistory } from "/static/history.js";
import { scheduleAnalysis, showTargetError, syncControls, torsionDocument } from "/static/panels.js";
import { state } from "/static/state.js";
import { $, readNumber } from "/static/util.js";
import { drawAll, stationCount } from "/static/view.js";

export const HANDLES = 7;
const gsvg = $("graph-svg");
const tsvg = $("graph-tau-svg");  // a space curve's torsion graph: handles of a drawn torsion target

// Linear interpolation of (xs, ys) at x (xs increasing; ends held).
export function interp(xs, ys, x) {
  if (x <= xs[0]) return ys[0];
  for (let i = 1; i < xs.length; i++) if (x <= xs[i]) return ys[i - 1] + ((x - xs[i - 1]) / (xs[i] - xs[i - 1])) * (ys[i] - ys[i - 1]);
  return ys[ys.length - 1];
}

// The handles shown on the graph: [{s, v}] in the graph's quantity, or [] when none apply.
export function graphHandles() {
  const t = state.design.target, info = state.targetInfo, q = $("graph-quantity").value;
  if (!t || !info || !info.s_bar || q === "symlog" || q === "lcg") return [];
  if (t.kind === "samples") return t.space === q ? t.s.map((s, i) => ({ s, v: t.values[i] })) : [];
  const vals = q === "radius" ? info.radius : info.curvature;
  return Array.from({ length: HANDLES }, (_, i) => {
    const s = i / (HANDLES - 1);
    return { s, v: interp(info.s_bar, vals, s) };
  });
}

function targetDocument(t) {
  return { format: "fairspline.target", version: 1, kind: "samples", space: t.space, s_bar: t.s, values: t.values, meta: {} };
}

// The document the live fair aims at: the drawn curvature target (or the target shown), with the
// design's torsion target on a space curve.
function liveDocument() {
  const t = state.design.target, tor = state.space ? state.design.torsion : null;
  const shown = state.targetInfo && state.targetInfo.target;
  let kdoc = null;
  if (t && t.kind === "samples") kdoc = targetDocument(t);
  else if (t && shown) kdoc = shown.kind === "space" ? shown.curvature : shown;
  if (!tor) return kdoc;
  return { format: "fairspline.target", version: 1, kind: "space", curvature: kdoc, torsion: torsionDocument(tor), torsion_weight: 1, meta: {} };
}

// The target line follows the handles at once; the error figures come with the fair's result.
function showLocalTarget(t) {
  const info = state.targetInfo;
  const vals = info.s_bar.map((s) => interp(t.s, t.values, s));
  state.targetInfo = Object.assign({}, info, {
    target: liveDocument(),
    curvature: t.space === "curvature" ? vals : vals.map((r) => 1 / r),
    radius: t.space === "radius" ? vals : vals.map((k) => 1 / k),
  });
}

function showLocalTorsion(tor) {
  const info = state.targetInfo;
  state.targetInfo = Object.assign({}, info, { target: liveDocument(), torsion: info.s_bar.map((s) => interp(tor.s, tor.values, s)) });
}

let run = null;        // {controller, id} of the live fair

function cancelRun() {
  if (!run) return;
  if (run.id) fetch(`/api/fair/${run.id}/cancel`, { method: "POST" });
  run.controller.abort();
  run = null;
}

// Fair the curve shown toward the handles' target (warm start), cancelling any run before.
async function liveFair() {
  const doc = liveDocument();
  if (!doc || !state.current) return;
  cancelRun();
  const tol = readNumber("fair-tolerance", "Max deviation", { positive: true, optional: true });
  if (tol === undefined) return;
  const body = { curve: state.current.doc, target: doc, ends: $("fair-ends").value, max_iterations: 40, stream: true };
  if (tol !== null) body.tolerance = tol;
  const me = { controller: new AbortController(), id: null };
  run = me;
  state.fairJob = me;
  const marks = state.metrics.graphEdit;
  let pending = null;
  try {
    await streamEvents("/api/fair", body, me.controller.signal, (kind, payload) => {
      if (run !== me) return;
      if (kind === "start") me.id = payload.job;
      else if (kind === "result") pending = applyResult(payload, tol, me);
      else if (kind === "error") $("fair-log").textContent = payload.detail;
    });
  } catch (e) {
    // cancelled by a newer change, or refused: say so unless a newer run has taken over
    if (run === me && e.name !== "AbortError") $("fair-log").textContent = e.message;
  }
  await pending;  // a space curve's stations come from the server
  if (run === me) { run = null; state.fairJob = null; marks.push({ kind: "idle", t: performance.now() }); }
}

async function applyResult(r, tol, me) {
  const c = makeCurve(r.curve);
  const m = stationCount(c);
  const samples = isSpace(r.curve) ? await spaceSamples(r.curve, m).catch(() => null) : sample(c, m);
  if (!samples || run !== me) return;
  const modified = { doc: r.curve, c, report: null, samples };
  const original = state.graphEdit ? state.graphEdit.original : state.current;
  state.compare = { original, modified, result: r, tolerance: tol };
  state.current = modified;
  state.targetInfo = Object.assign({}, state.targetInfo, r.error);
  state.metrics.graphEdit.push({ kind: "result", t: performance.now(), status: r.status, rms: r.error.rms_relative_error });
  showResult(r);
  showTargetError();
  $("btn-accept").hidden = false; $("btn-revert").hidden = false;
  drawAll();
  scheduleAnalysis();
}

function valueAt(clientY, geo = state.graphGeometry, el = gsvg) {
  const r = el.getBoundingClientRect();
  const { H } = geo.g;
  const y = clientY - r.top;
  const top = 8, bottom = H - 26;  // the graph's margins (graph.js MARGIN)
  return geo.hi - ((y - top) / (bottom - top)) * (geo.hi - geo.lo);
}

function onDown(ev) {
  const k = ev.target.dataset && ev.target.dataset.gh;
  if (k === undefined || !state.current) return;
  const handles = graphHandles();
  pushHistory();
  const q = $("graph-quantity").value;
  state.design.target = { kind: "samples", space: q, s: handles.map((h) => h.s), values: handles.map((h) => h.v) };
  // the curve before the first change is the one Revert goes back to
  const original = state.compare ? state.compare.original : state.current;
  state.graphEdit = { k: +k, original };
  syncControls();
  gsvg.setPointerCapture(ev.pointerId);
  ev.preventDefault();
}

function onMove(ev) {
  const d = state.graphEdit;
  if (!d || d.k === null || d.torsion) return;
  const t = state.design.target;
  t.values = t.values.slice();
  t.values[d.k] = valueAt(ev.clientY);
  state.metrics.graphEdit.push({ kind: "move", t: performance.now() });
  markFairStale();
  showLocalTarget(t);
  drawAll();
  liveFair();
}

function onUp() {
  if (state.graphEdit) state.graphEdit.k = null;
}

// The torsion graph's handles: the same live fair, toward the drawn torsion (and the curvature target).
function onTorsionDown(ev) {
  const k = ev.target.dataset && ev.target.dataset.th;
  if (k === undefined || !state.current || !state.design.torsion) return;
  pushHistory();
  const original = state.compare ? state.compare.original : state.current;
  state.graphEdit = { k: +k, original, torsion: true };
  tsvg.setPointerCapture(ev.pointerId);
  ev.preventDefault();
}

function onTorsionMove(ev) {
  const d = state.graphEdit;
  if (!d || d.k === null || !d.torsion || !state.tauGeometry) return;
  const tor = state.design.torsion;
  tor.values = tor.values.slice();
  tor.values[d.k] = valueAt(ev.clientY, state.tauGeometry, tsvg);
  state.metrics.graphEdit.push({ kind: "move", t: performance.now() });
  markFairStale();
  showLocalTorsion(tor);
  drawAll();
  liveFair();
}

export function wireTargetEdit() {
  tsvg.addEventListener("pointerdown", onTorsionDown);
  tsvg.addEventListener("pointermove", onTorsionMove);
  tsvg.addEventListener("pointerup", onUp);
  gsvg.addEventListener("pointerdown", onDown);
  gsvg.addEventListener("pointermove", onMove);
  gsvg.addEventListener("pointerup", onUp);
}
