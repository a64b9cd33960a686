// fairspline editor: the side panels — fit report, fairness figures, the live system badge,
// and the target distribution controls (paper §4) with the target's error on the curve.
import { api } from "/static/api.js";
import { drawGraph } from "/static/graph.js";
import { pushHistory } from "/static/history.js";
import { liveSystem, state } from "/static/state.js";
import { drawnTarget } from "/static/targetedit.js";
import { $, fmt, h, pct } from "/static/util.js";

const tableRows = (table, rows) => table.replaceChildren(...rows.map(([k, v]) => h("tr", {}, h("td", {}, k), h("td", {}, v))));

// ------------------------------------------------------------------ report
function modificationRows(compare) {
  const r = compare.result;
  if (r.automatic) {  // no given target: the errors would be against the result's own distribution
    return [
      ["— fair within tolerance —", r.cancelled ? "cancelled" : r.status],
      ["trials", r.iterations],
      ["max deviation from original", fmt(r.max_deviation, 4)],
      ["perimeter after", fmt(compare.modified.samples.perimeter, 6)],
    ];
  }
  return [
    ["— modification —", r.cancelled ? "cancelled" : r.status],
    ["iterations", r.iterations],
    ["rms relative radius error", `${pct(r.original_error.rms_relative_error)} → ${pct(r.error.rms_relative_error)}`],
    ["max relative radius error", `${pct(r.original_error.max_relative_error)} → ${pct(r.error.max_relative_error)}`],
    ["max deviation from original", fmt(r.max_deviation, 4)],
    ["perimeter after", fmt(compare.modified.samples.perimeter, 6)],
  ];
}

// What the report table shows now: a drag's redraws keep the same report (the server's last,
// until it confirms the page's curve), and rebuilding the table would cost a layout each move.
let reportShown = null;

export function drawReport(rep) {
  const t = $("report-table");
  const { design, compare } = state;
  // (a comparison's rows follow its running result: always redrawn)
  const key = compare || !rep ? null : [rep, design.curve ? design.curveLabel || "" : null];
  if (key && reportShown && key.every((v, i) => v === reportShown[i])) return;
  reportShown = key;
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
  if (compare) rows.push(...modificationRows(compare));
  tableRows(t, rows);
}

export function drawLiveSystem() {
  const { eq, unknowns, kind } = liveSystem();
  const b = $("system-live"), text = `${kind}: ${eq} equations, ${unknowns} unknowns`;
  if (b.textContent !== text) b.textContent = text;  // unchanged while a point is dragged
  if (b.className !== `badge ${kind}`) b.className = `badge ${kind}`;
}

// ------------------------------------------------------------------ fairness figures
export function scheduleAnalysis() {
  // fs.analyze's fairness figures, once the curve has stopped changing for a moment
  const rq = state.requests;
  clearTimeout(rq.analysisTimer);
  rq.analysisTimer = setTimeout(async () => {
    if (!state.current) return;
    const seq = ++rq.analysis;
    try {
      const out = await api("/api/analyze", { curve: state.current.doc, samples: 2 });
      if (seq === rq.analysis) drawAnalysis(out.analysis, out.analysis_error);
    } catch (e) { if (seq === rq.analysis) drawAnalysis(null); }
  }, 150);
}

function drawAnalysis(a, why) {
  const t = $("analysis-table");
  t.replaceChildren();
  if (why) tableRows(t, [["figures", h("span", { id: "analysis-error" }, why)]]);
  if (!a) return;
  tableRows(t, [
    ["curvature extrema", a.n_curvature_extrema],
    [a.dimension === 3 ? "zeros of κ" : "inflections", a.n_inflections],
    ["min |radius|", fmt(a.min_radius, 4)],
    ["curvature range", `${fmt(a.min_curvature, 4)} … ${fmt(a.max_curvature, 4)}`],
    ["∫ (dκ/ds)² ds", fmt(a.curvature_variation_energy, 6)],
    // a space curve's torsion figures (fs.analyze in 3D)
    ...(a.dimension === 3 ? [
      ["torsion sign changes", a.n_torsion_sign_changes],
      ["max |τ|", fmt(a.max_abs_torsion, 4)],
      ["∫ τ² ds", fmt(a.torsion_energy, 6)],
      ["planarity (max distance from a plane)", fmt(a.planarity, 4)],
    ] : []),
  ].map(([k, v]) => [k, v ?? "–"]));
}

// ------------------------------------------------------------------ targets
// The report, figures and badge of a new curve, and (unless comparing) its target error soon.
export function scheduleTargetRefresh() {
  scheduleAnalysis();
  drawReport(state.design.curve ? null : state.current && state.current.report);
  drawLiveSystem();
  if (state.compare) return;
  clearTimeout(state.requests.targetTimer);
  state.requests.targetTimer = setTimeout(refreshTarget, 60);
}

// The torsion target document of the design's torsion (space curves): drawn stations, or zero.
export function torsionDocument(tor) {
  const base = { format: "fairspline.target", version: 1, space: "torsion", meta: {} };
  if (tor.kind === "planar") return { ...base, kind: "polynomial", coefficients: [0] };
  return { ...base, kind: "samples", s_bar: tor.s, values: tor.values };
}

function targetRequest() {
  const t = state.design.target, tor = state.space ? state.design.torsion : null;
  if ((!t && !tor) || !state.current) return null;
  // no curvature target with a torsion one: the curvature is left free (kind "none")
  // a drawn target's stations are dense (a narrow peak kept): its figures at as many stations
  const stations = t && t.kind === "samples" && t.s ? Math.min(2001, Math.max(201, t.s.length)) : 201;
  const body = { curve: state.current.doc, kind: t ? t.kind : "none", samples: stations };
  if (tor) body.torsion = torsionDocument(tor);
  if (!t) return body;
  if (t.kind === "polynomial") Object.assign(body, { coefficients: t.coefficients, space: t.space });
  if (t.kind === "smoothed") Object.assign(body, { window: t.window, iterations: t.iterations, space: t.space || "auto" });
  if (t.kind === "samples") Object.assign(body, { s: t.s, values: t.values, space: t.space });
  if (FAMILY_PARAMS[t.kind]) body.params = t.params || {};
  return body;
}

export async function refreshTarget() {
  // Only the answer to the latest request is shown (a slider moves faster than the server).
  const rq = state.requests;
  const seq = ++rq.target;
  const body = targetRequest();
  if (!body) { state.targetInfo = null; showTargetError(); drawGraph(); return; }
  try {
    const out = await api("/api/target", body);
    if (seq !== rq.target) return;
    state.targetInfo = out;
    showTargetError();
  } catch (e) {
    if (seq !== rq.target) return;
    state.targetInfo = null;
    showTargetError(e.message);
  }
  drawGraph();
}

// The target's error on the curve, or `msg` (the server's message, shown as text).
export function showTargetError(msg) {
  const box = $("target-error");
  const t = state.targetInfo;
  $("btn-modify").disabled = !(t && state.current) || !!state.fairJob;
  if (msg) { box.replaceChildren(h("span", { style: "color:#b91c1c" }, msg)); return; }
  if (!t) { box.textContent = ""; return; }
  if (state.compare && state.compare.result.automatic) {
    // no target was given: the one shown is what the faired curve reached, so its error says nothing
    box.replaceChildren(h("span", { id: "target-reached" }, "target shown: the curvature the faired curve reached"));
    return;
  }
  const torsion = t.rms_torsion_error !== null && t.rms_torsion_error !== undefined ? [h("br"),
    "torsion error: rms ", h("b", { id: "error-t-rms" }, pct(t.rms_torsion_error)), ", max ", h("b", {}, pct(t.max_torsion_error))] : [];
  box.replaceChildren(
    t.torsion ? "error vs target (radius or torsion): rms " : "radius error vs target: rms ", h("b", { id: "error-rms" }, pct(t.rms_relative_error)),
    ", max ", h("b", { id: "error-max" }, pct(t.max_relative_error)),
    ...(t.curvature ? [h("br"), "curvature error: rms ", h("b", { id: "error-k-rms" }, pct(t.rms_curvature_error)),
      ", max ", h("b", {}, pct(t.max_curvature_error))] : []),
    ...torsion,
  );
}

async function fitTarget() {
  if (!state.current) return;
  const degree = +$("poly-degree").value, space = $("poly-space").value;
  try {
    const seq = ++state.requests.target;
    const out = await api("/api/target", { curve: state.current.doc, kind: "polynomial_fit", degree, space, samples: 201 });
    if (seq !== state.requests.target) return;
    pushHistory();
    state.design.target = { kind: "polynomial", coefficients: out.coefficients, space: out.space || space, degree };
    state.targetInfo = out;
    renderCoefficients();
    showTargetError();
    drawGraph();
  } catch (e) { showTargetError(e.message); }
}

// An editable number of a target (coefficient or family parameter).
function numberInput(id, value) {
  const inp = document.createElement("input");
  inp.type = "number"; inp.step = "any"; inp.id = id; inp.value = value;
  return inp;
}

function renderCoefficients() {
  const box = $("poly-coeffs");
  box.replaceChildren();
  const t = state.design.target;
  if (!t || t.kind !== "polynomial" || !t.coefficients) return;
  t.coefficients.forEach((c, i) => {
    const lab = document.createElement("span");
    lab.textContent = `${t.space === "curvature" ? "κ" : "ρ"} c${i}${i ? ` · s̄${i > 1 ? ["", "", "²", "³"][i] : ""}` : ""}`;
    const inp = numberInput(`coef-${i}`, +c.toPrecision(8));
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
  const t = state.design.target;
  for (const [name, label, def] of spec) {
    let v = t.params[name];
    if (v === undefined) v = def ?? guessParam(name);
    t.params[name] = v;
    const inp = numberInput(`param-${name}`, +(+v).toPrecision(6));
    inp.addEventListener("change", () => {
      const x = parseFloat(inp.value);
      if (!Number.isFinite(x) || x === t.params[name]) return;
      pushHistory();
      t.params[name] = x;
      refreshTarget();
    });
    box.appendChild(h("label", {}, label + " ", inp));
  }
}

// A starting value of a family parameter from the current curve's curvature.
function guessParam(name) {
  const s = state.current && state.current.samples;
  if (!s) return 1;
  const k0 = s.kappa[Math.round(s.m * 0.05)], k1 = s.kappa[Math.round(s.m * 0.95)];
  let mean = 0;
  for (let i = 0; i < s.m; i++) mean += s.kappa[i] / s.m;
  const guesses = {
    radius: mean !== 0 ? 1 / mean : 1,
    curvature_start: k0,
    curvature_end: k1,
    radius_start: k0 !== 0 ? 1 / k0 : 1,
    radius_end: k1 !== 0 ? 1 / k1 : 1,
  };
  return name in guesses ? guesses[name] : 1;
}

function showTargetOptions(kind) {
  $("target-poly").hidden = kind !== "polynomial_fit";
  $("target-smooth").hidden = kind !== "smoothed";
  $("target-family").hidden = !FAMILY_PARAMS[kind];
}

function onTargetKind() {
  const kind = $("target-kind").value;
  showTargetOptions(kind);
  pushHistory();
  const { design } = state;
  if (kind === "none" || kind === "polynomial_fit") {
    design.target = null;  // a polynomial fit is set by "Fit target"
  } else if (kind === "samples") {
    // a free-form target through handles on the graph: the curve's own curvature at dense
    // stations, the handles where the distribution needs them (targetedit.js)
    design.target = state.current ? drawnTarget(state.current) : { kind: "samples", space: "curvature", s: [0, 1], values: [0, 0], handles: [0, 1] };
    $("graph-quantity").value = "curvature";
  } else if (kind === "smoothed") {
    design.target = { kind: "smoothed", window: +$("smooth-window").value, iterations: +$("smooth-iterations").value, space: $("smooth-space").value };
  } else {
    design.target = { kind, params: {} };
    renderFamily(kind);
  }
  renderCoefficients();
  refreshTarget();
}

// Space curves: the torsion target — free, drawn with handles on the τ graph (starting at the
// curve's own torsion; stations where it is undefined take the nearest defined value), or zero.
function onTorsionKind() {
  const kind = $("torsion-kind").value;
  pushHistory();
  const { design } = state;
  if (kind === "free") design.torsion = null;
  else if (kind === "planar") design.torsion = { kind: "planar" };
  else {
    const cs = state.current && state.current.samples;
    const st = Array.from({ length: 7 }, (_, i) => i / 6);
    const at = (sb) => {
      if (!cs || !cs.tau) return 0;
      const j = Math.min(cs.m - 1, Math.round(sb * (cs.m - 1)));
      for (let d = 0; d < cs.m; d++) {
        for (const k of [j - d, j + d]) if (k >= 0 && k < cs.m && Number.isFinite(cs.tau[k])) return cs.tau[k];
      }
      return 0;
    };
    design.torsion = { kind: "samples", s: st, values: st.map(at) };
  }
  refreshTarget();
}

// Every control of the design shows the design (after undo, redo or loading).
export function syncControls() {
  const { design } = state;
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
  $("torsion-kind").value = design.torsion ? design.torsion.kind : "free";
  showTargetOptions(kind);
  if (t && t.kind === "smoothed") {
    $("smooth-window").value = t.window; $("smooth-iterations").value = t.iterations;
    $("smooth-space").value = t.space || "auto";
    $("smooth-iterations-out").textContent = t.iterations;
  }
  if (t && FAMILY_PARAMS[t.kind]) renderFamily(t.kind);
  renderCoefficients();
  drawLiveSystem();
}

function onSmoothed(update, refresh = refreshTarget) {
  return () => {
    const t = state.design.target;
    if (t && t.kind === "smoothed") { update(t); refresh(); }
  };
}

export function wireTargets() {
  $("target-kind").addEventListener("change", onTargetKind);
  $("torsion-kind").addEventListener("change", onTorsionKind);
  $("btn-fit-target").addEventListener("click", fitTarget);
  $("smooth-window").addEventListener("change", onSmoothed((t) => { pushHistory(); t.window = +$("smooth-window").value; }));
  $("smooth-space").addEventListener("change", onSmoothed((t) => { pushHistory(); t.space = $("smooth-space").value; }));
  const iterations = onSmoothed((t) => { t.iterations = +$("smooth-iterations").value; }, scheduleTargetRefresh);
  $("smooth-iterations").addEventListener("input", () => {
    $("smooth-iterations-out").textContent = $("smooth-iterations").value;
    iterations();
  });
}
