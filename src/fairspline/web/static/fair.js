// fairspline editor: shape modification — toward the target (paper Eqs. 17–20, "Modify") or
// automatic, the fairest curve within a tolerance ("Fair within tolerance").  One Tolerance
// field bounds both, and every live fair of the graph's handles (targetedit.js): how far the
// curve may move, in curve units, by default 0.5 % of the curve's size.  Either is a
// streamed server job with live progress, then original and modified are shown side by side
// (the modified curve coloured by its distance from the original) until the user accepts or
// reverts.
import { guiWords, streamEvents } from "/static/api.js";
import { pushHistory } from "/static/history.js";
import { drawReport, scheduleAnalysis, scheduleTargetRefresh, showTargetError } from "/static/panels.js";
import { curveEntry } from "/static/samples.js";
import { state } from "/static/state.js";
import { $, fmt, h, pct, readNumber, setStatus } from "/static/util.js";
import { drawAll, stationCount } from "/static/view.js";

const errorText = (msg) => h("span", { style: "color:#b91c1c" }, msg);

// The fields every fairing shares, read and checked; null (with a message shown) when one is bad.
function commonRequest() {
  const maxIter = readNumber("fair-max-iter", "Max iterations", { integer: true, min: 1, max: 1000 });
  if (maxIter === undefined) return null;
  const body = { curve: state.current.doc, stream: true, max_iterations: maxIter ?? 60, ends: $("fair-ends").value };
  // the given points count against the tolerance when the curve was made from them
  if (!state.design.curve && state.design.points.length) body.points = state.design.points;
  return body;
}

// The default tolerance: this fraction of the curve's size (curveSize), the δ docs/fairing.md
// uses.
export const TOLERANCE_FRACTION = 0.005;

// The size of a curve entry: the diagonal of its control points' bounding box (BSpline.size,
// the library's length scale for relative tolerances).
export function curveSize(entry) {
  const cps = entry && entry.doc && entry.doc.control_points;
  if (!cps || !cps.length) return null;
  let sum = 0;
  for (let j = 0; j < cps[0].length; j++) {
    let lo = Infinity, hi = -Infinity;
    for (const p of cps) { lo = Math.min(lo, p[j]); hi = Math.max(hi, p[j]); }
    if (hi > lo) sum += (hi - lo) ** 2;
  }
  return sum > 0 ? Math.sqrt(sum) : null;
}

const round3 = (v) => String(+v.toPrecision(3));

// The tolerance field's value, checked (a message beside the field when it is not acceptable).
export function readTolerance() {
  return readNumber("auto-tolerance", "Tolerance", { positive: true });
}

// Set the tolerance field to `value` (curve units), meant for curves of size `size`.
export function setTolerance(value, size) {
  $("auto-tolerance").value = round3(value);
  state.toleranceSize = size;
  showToleranceScale();
}

// A new curve was opened (example, import, design, a glyph closed): unless the field's value was
// set for a curve of about this size (within 10 %), it becomes TOLERANCE_FRACTION of this size.
export function adoptTolerance(entry = state.current) {
  const size = curveSize(entry);
  if (!size) return;
  const ref = state.toleranceSize;
  if (ref && Math.abs(Math.log(size / ref)) <= Math.log(1.1) && $("auto-tolerance").value.trim() !== "") {
    showToleranceScale();
    return;
  }
  setTolerance(TOLERANCE_FRACTION * size, size);
}

// Beside the field: its units and what it is as a part of the curve's size.
export function showToleranceScale() {
  const out = $("tolerance-scale");
  if (!out) return;
  const size = curveSize(state.current), v = Number($("auto-tolerance").value);
  out.textContent = size && v > 0 ? `curve units · ${(100 * v / size).toPrecision(2)} % of the size ${round3(size)}` : "curve units";
}

function modifyRequest() {
  const tol = readTolerance();
  if (tol === undefined) return null;
  const body = commonRequest();
  if (!body) return null;
  body.target = state.targetInfo.target;
  body.tolerance = tol;
  return body;
}

function autoRequest() {
  const tol = readTolerance();
  if (tol === undefined) return null;
  const body = commonRequest();
  if (!body) return null;
  return Object.assign(body, { target: "auto", tolerance: tol });
}

function showRunning(running, maxIterations) {
  $("btn-cancel").hidden = !running;
  $("btn-auto-fair").disabled = running;
  const prog = $("fair-progress");
  prog.hidden = !running;
  if (running) { $("btn-modify").disabled = true; prog.max = maxIterations; prog.value = 0; }
}

function showProgress(p) {
  const prog = $("fair-progress");
  prog.value = p.iteration ?? prog.value + 1;
  const what = p.status === "searching" ? "trial " : "iteration ";
  $("fair-log").replaceChildren(what, h("b", {}, p.iteration ?? "?"),
    p.cost !== null && p.cost !== undefined ? ` · cost ${fmt(p.cost, 6)}` : "",
    p.rms_relative_error !== null && p.rms_relative_error !== undefined ? ` · rms ${pct(p.rms_relative_error)}` : "");
}

const beforeAfter = (a, b, d) => `${d === undefined ? a ?? "–" : fmt(a, d)} → ${d === undefined ? b ?? "–" : fmt(b, d)}`;

// The result of any fairing: its status and reason as the result gives them (a run is
// "converged" only when the result says so), how far the curve moved (the API's
// max_deviation), perimeter, curvature extrema and inflections before and after.
// The result's status as the page says it: the library's own word, except its one identifier.
const STATUS_WORDS = { max_iterations: "stopped at Max iterations" };

export function showResult(r) {
  const status = r.cancelled ? "cancelled" : STATUS_WORDS[r.status] || r.status;
  // a modification the tolerance held back says so (its reason starts "tolerance:")
  const held = !r.automatic && r.status === "constrained" && /^tolerance\b/.test(r.reason || "");
  $("fair-log").classList.remove("stale");
  $("fair-log").replaceChildren(h("b", { id: "fair-status" }, status),
    held ? h("span", { id: "fair-held" }, ` by the tolerance (${fmt(r.tolerance, 4)})`) : "",
    ` after ${r.iterations} ${r.automatic ? "trials" : "iterations"}`,
    r.automatic ? "" : ` · rms ${pct(r.original_error.rms_relative_error)} → ${pct(r.error.rms_relative_error)}`,
    // where the result is worse than the curve it started from, said beside the status
    (r.warnings || []).length ? h("div", { id: "fair-warnings" }, "worse than before: " + r.warnings.join("; ")) : "");
  const rows = [
    ["status", h("span", { id: "summary-status" }, status)],
    ["reason", h("span", { id: "summary-reason" }, guiWords(r.reason || r.message || "–"))],
    ["max deviation", h("b", { id: "summary-max-dev" }, fmt(r.max_deviation, 4))],
    ["perimeter", beforeAfter(r.perimeter_before, r.perimeter_after, 4)],
    ["curvature extrema", h("span", { id: "summary-extrema" }, beforeAfter(r.extrema_before, r.extrema_after))],
    ["inflections", h("span", { id: "summary-inflections" }, beforeAfter(r.inflections_before, r.inflections_after))],
  ];
  if (r.tolerance !== null && r.tolerance !== undefined) rows.splice(3, 0, ["tolerance", fmt(r.tolerance, 4)]);
  const t = $("fair-summary");
  t.classList.remove("stale");
  t.replaceChildren(...rows.map(([k, v]) => h("tr", {}, h("td", {}, k), h("td", {}, v))));
}

// The fairing readouts describe a curve that was edited since: keep them, visibly out of date.
export function markFairStale() {
  const t = $("fair-summary");
  if (!t.rows.length || t.classList.contains("stale")) return;
  t.classList.add("stale");
  $("fair-log").classList.add("stale");
  $("fair-log").replaceChildren("out of date: the curve was edited after the fairing");
}

async function runFair(body) {
  const original = state.current;
  const controller = new AbortController();
  state.fairJob = { controller, id: null };
  showRunning(true, body.target === "auto" ? 40 : body.max_iterations);
  $("fair-log").classList.remove("stale");
  $("fair-log").textContent = "starting…";
  $("fair-summary").replaceChildren();
  let result = null, failure = null;
  try {
    await streamEvents("/api/fair", body, controller.signal, (kind, payload) => {
      if (kind === "start") state.fairJob.id = payload.job;
      else if (kind === "progress") showProgress(payload);
      else if (kind === "result") result = payload;
      else if (kind === "error") failure = payload.detail;
    });
  } catch (e) {
    failure = e.name === "AbortError" ? "cancelled" : e.message;
  }
  // the modified curve's stations (a space curve's from the server) before the job counts as done
  let modified = null;
  if (result) {
    try { modified = await curveEntry(result.curve, null, stationCount); } catch (e) { failure = e.message; result = null; }
  }
  state.fairJob = null;
  showRunning(false);
  if (!result) {
    $("fair-log").replaceChildren(errorText(failure || "no result"));
    showTargetError();
    return;
  }
  state.compare = { original, modified, result, tolerance: body.tolerance ?? null };
  state.current = modified;
  // automatic fairing answers with the distribution it met: shown as the target meanwhile
  const tgt = result.target ? { target: result.target } : state.targetInfo;
  state.targetInfo = tgt ? Object.assign({}, tgt, result.error) : null;
  showResult(result);
  showTargetError();
  $("btn-accept").hidden = false; $("btn-revert").hidden = false;
  $("btn-modify").disabled = true;
  drawAll();
  drawReport(original.report);
  scheduleAnalysis();
}

// Run a modification of the current curve toward the current target.
function modify() {
  if (!state.current || !state.targetInfo || state.fairJob) return;
  const body = modifyRequest();
  if (body) runFair(body);
}

// The fairest curve within the tolerance field's distance (no target).
function fairWithinTolerance() {
  if (!state.current || state.fairJob) return;
  if (state.compare) endCompare(false);
  const body = autoRequest();
  if (body) runFair(body);
}

function cancelFair() {
  const job = state.fairJob;
  if (!job) return;
  if (job.id) fetch(`/api/fair/${job.id}/cancel`, { method: "POST" });
  else job.controller.abort();
}

// Keep the modified curve (accept: it becomes the design, edited by its control points) or
// go back to the original.
export function endCompare(accept) {
  const { compare, design } = state;
  if (!compare) return;
  if (accept) {
    pushHistory();
    design.curve = compare.modified.doc;
    design.curveLabel = compare.result.automatic ? "faired curve" : "modified curve";
    state.current = compare.modified;
  } else {
    state.current = compare.original;
    $("fair-summary").replaceChildren();
  }
  state.compare = null;
  state.graphEdit = null;
  $("btn-accept").hidden = true; $("btn-revert").hidden = true;
  if (accept) setStatus("accepted: drag the control points to edit the curve, or “Edit points”");
  else $("fair-log").textContent = "reverted";
  drawAll();
  scheduleTargetRefresh();
}

// Editing while original and modified are shown side by side drops the modification.
export function leaveCompare() {
  if (state.compare) endCompare(false);
}

export function wireFair() {
  $("btn-modify").addEventListener("click", modify);
  $("btn-auto-fair").addEventListener("click", fairWithinTolerance);
  $("btn-cancel").addEventListener("click", cancelFair);
  $("btn-accept").addEventListener("click", () => endCompare(true));
  $("btn-revert").addEventListener("click", () => endCompare(false));
  // a value typed is meant for the curve shown
  $("auto-tolerance").addEventListener("change", () => { state.toleranceSize = curveSize(state.current); showToleranceScale(); });
  $("auto-tolerance").addEventListener("input", showToleranceScale);
}

export { modify, fairWithinTolerance };
