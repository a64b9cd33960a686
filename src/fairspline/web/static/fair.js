// fairspline editor: shape modification toward the target (paper Eqs. 17–20) — a streamed
// server job with live progress, then original and modified shown side by side until the
// user accepts or reverts.
import { streamEvents } from "/static/api.js";
import { makeCurve, sample } from "/static/curvemath.js";
import { pushHistory } from "/static/history.js";
import { drawReport, scheduleAnalysis, scheduleTargetRefresh, showTargetError } from "/static/panels.js";
import { state } from "/static/state.js";
import { $, fmt, h, pct } from "/static/util.js";
import { drawAll, stationCount } from "/static/view.js";

const errorText = (msg) => h("span", { style: "color:#b91c1c" }, msg);

function fairRequest() {
  const body = {
    curve: state.current.doc, target: state.targetInfo.target, stream: true,
    max_iterations: Math.max(1, Math.min(1000, +$("fair-max-iter").value || 60)),
  };
  if ($("fair-ends").value) body.ends = $("fair-ends").value;
  const tol = parseFloat($("fair-tolerance").value);
  if (Number.isFinite(tol) && tol > 0) body.tolerance = tol;
  return body;
}

function showRunning(running, maxIterations) {
  $("btn-cancel").hidden = !running;
  const prog = $("fair-progress");
  prog.hidden = !running;
  if (running) { $("btn-modify").disabled = true; prog.max = maxIterations; prog.value = 0; }
}

function showProgress(p) {
  const prog = $("fair-progress");
  prog.value = p.iteration ?? prog.value + 1;
  $("fair-log").replaceChildren("iteration ", h("b", {}, p.iteration ?? "?"), ` · cost ${fmt(p.cost, 6)}` +
    (p.rms_relative_error !== undefined ? ` · rms ${pct(p.rms_relative_error)}` : ""));
}

function showResult(r) {
  const moved = r.max_deviation !== null && r.max_deviation !== undefined ? ` · moved ≤ ${fmt(r.max_deviation, 3)}` : "";
  $("fair-log").replaceChildren(`${r.cancelled ? "cancelled" : r.status} after `, h("b", {}, r.iterations),
    ` iterations · rms ${pct(r.original_error.rms_relative_error)} → `, h("b", {}, pct(r.error.rms_relative_error)), moved);
}

// Run a modification of the current curve toward the current target.
async function modify() {
  if (!state.current || !state.targetInfo) return;
  const original = state.current;
  const body = fairRequest();
  const controller = new AbortController();
  state.fairJob = { controller, id: null };
  showRunning(true, body.max_iterations);
  $("fair-log").textContent = "starting…";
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
  state.fairJob = null;
  showRunning(false);
  if (!result) {
    $("fair-log").replaceChildren(errorText(failure || "no result"));
    showTargetError();
    return;
  }
  const c = makeCurve(result.curve);
  const modified = { doc: result.curve, c, report: null, samples: sample(c, stationCount(c)) };
  state.compare = { original, modified, result };
  state.current = modified;
  state.targetInfo = Object.assign({}, state.targetInfo, result.error);
  showResult(result);
  showTargetError();
  $("btn-accept").hidden = false; $("btn-revert").hidden = false;
  $("btn-modify").disabled = true;
  drawAll();
  drawReport(original.report);
  scheduleAnalysis();
}

function cancelFair() {
  const job = state.fairJob;
  if (!job) return;
  if (job.id) fetch(`/api/fair/${job.id}/cancel`, { method: "POST" });
  else job.controller.abort();
}

// Keep the modified curve (accept) or go back to the original.
export function endCompare(accept) {
  const { compare, design } = state;
  if (!compare) return;
  if (accept) {
    pushHistory();
    design.curve = compare.modified.doc;
    design.curveLabel = "modified curve";
    state.current = compare.modified;
  } else {
    state.current = compare.original;
  }
  state.compare = null;
  $("btn-accept").hidden = true; $("btn-revert").hidden = true;
  $("fair-log").textContent = accept ? "modified curve accepted (moving a point regenerates from the points)" : "reverted";
  drawAll();
  scheduleTargetRefresh();
}

// Editing while original and modified are shown side by side drops the modification.
export function leaveCompare() {
  if (state.compare) endCompare(false);
}

export function wireFair() {
  $("btn-modify").addEventListener("click", modify);
  $("btn-cancel").addEventListener("click", cancelFair);
  $("btn-accept").addEventListener("click", () => endCompare(true));
  $("btn-revert").addEventListener("click", () => endCompare(false));
}
