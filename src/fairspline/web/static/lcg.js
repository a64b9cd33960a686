// fairspline editor: the logarithmic curvature graph (LCG) — ln ρ against ln(ds / d ln ρ) =
// ln(ρ |ds/dρ|) for the current curve, its least-squares line and slope α, and a log-aesthetic
// target's own line.  A log-aesthetic curve's LCG is a line of slope α (1: logarithmic spiral,
// −1: clothoid).  The server computes the graph (fairspline.analysis.log_curvature_graph).
import { api } from "/static/api.js";
import { state } from "/static/state.js";
import { $, fmt, niceStep, svgEl, swatch, tick } from "/static/util.js";

const MARGIN = { l: 52, r: 10, t: 8, b: 26 };

// The answer for the curve and target shown, else null (and one request on its way).
function graphData(redraw) {
  const doc = state.current.doc;
  const tdoc = state.targetInfo && state.targetInfo.target && state.targetInfo.target.kind === "log_aesthetic"
    ? state.targetInfo.target : null;
  const have = state.lcg;
  if (have && have.doc === doc && have.tdoc === tdoc) return have.data;
  const rq = state.requests;
  clearTimeout(rq.lcgTimer);
  rq.lcgTimer = setTimeout(async () => {
    const seq = rq.lcg = (rq.lcg || 0) + 1;
    let data;
    try {
      data = await api("/api/lcg", { curve: doc, samples: 201, target: tdoc });
    } catch (e) { data = { error: e.message }; }
    if (seq !== rq.lcg) return;
    state.lcg = { doc, tdoc, data };
    redraw();
  }, 80);
  return null;
}

export function drawLcg(gsvg, redraw) {
  const text = (attrs, s, id) => {
    const el = svgEl("text", { ...attrs, class: "g-text" }, gsvg);
    if (id) el.id = id;
    el.textContent = s;
    return el;
  };
  const r = gsvg.getBoundingClientRect();
  const W = r.width, H = r.height;
  const data = graphData(redraw);
  const legend = [swatch("background:var(--accent)"), "curve", swatch("border-color:#111827", "dashed"), "least-squares line"];
  if (!data || data.error || !data.log_rho.length) {
    text({ x: W / 2, y: H / 2, "text-anchor": "middle" },
      !data ? "computing the logarithmic curvature graph…"
        : data.error || "no stations with monotone, uncapped curvature: the graph is empty");
    $("graph-legend").replaceChildren(...legend);
    return;
  }
  const xs = data.log_rho, ys = data.log_ds_dlogrho;
  const tl = data.target && data.target.intercept !== null ? data.target : null;
  const ok = (v) => v !== null && Number.isFinite(v);
  // x: every station; y: the 2nd to 98th percentile (near a curvature extremum ds/d ln ρ soars)
  let xlo = Math.min(...xs.filter(ok)), xhi = Math.max(...xs.filter(ok));
  const sorted = ys.filter(ok).sort((a, b) => a - b);
  let ylo = sorted[Math.floor(0.02 * (sorted.length - 1))], yhi = sorted[Math.ceil(0.98 * (sorted.length - 1))];
  const lineY = (l, x) => l.alpha * x + l.intercept;
  if (tl) {
    xlo = Math.min(xlo, tl.log_rho_start, tl.log_rho_end); xhi = Math.max(xhi, tl.log_rho_start, tl.log_rho_end);
    for (const x of [tl.log_rho_start, tl.log_rho_end]) { ylo = Math.min(ylo, lineY(tl, x)); yhi = Math.max(yhi, lineY(tl, x)); }
  }
  if (!(xhi > xlo)) { xlo -= 1; xhi += 1; }
  if (!(yhi > ylo)) { ylo -= 1; yhi += 1; }
  const px = 0.05 * (xhi - xlo), py = 0.1 * (yhi - ylo);
  xlo -= px; xhi += px; ylo -= py; yhi += py;
  const X = (v) => MARGIN.l + (v - xlo) / (xhi - xlo) * (W - MARGIN.l - MARGIN.r);
  const Y = (v) => MARGIN.t + (yhi - Math.max(ylo, Math.min(yhi, v))) / (yhi - ylo) * (H - MARGIN.t - MARGIN.b);
  svgEl("rect", { x: MARGIN.l, y: MARGIN.t, width: W - MARGIN.l - MARGIN.r, height: H - MARGIN.t - MARGIN.b, fill: "#fbfbfd", stroke: "#e5e7eb" }, gsvg);
  const ys_ = niceStep(yhi - ylo, 5), xs_ = niceStep(xhi - xlo, 6);
  for (let v = Math.ceil(ylo / ys_) * ys_; v <= yhi; v += ys_) {
    svgEl("line", { x1: MARGIN.l, x2: W - MARGIN.r, y1: Y(v), y2: Y(v), class: "grid" }, gsvg);
    text({ x: MARGIN.l - 4, y: Y(v) + 4, "text-anchor": "end" }, tick(v, ys_));
  }
  for (let v = Math.ceil(xlo / xs_) * xs_; v <= xhi; v += xs_) {
    svgEl("line", { x1: X(v), x2: X(v), y1: MARGIN.t, y2: H - MARGIN.b, class: "grid" }, gsvg);
    text({ x: X(v), y: H - 10, "text-anchor": "middle" }, tick(v, xs_));
  }
  text({ x: W - MARGIN.r - 4, y: H - MARGIN.b - 6, "text-anchor": "end" }, "ln ρ");
  text({ x: MARGIN.l + 4, y: MARGIN.t + 12 }, "ln(ds / d ln ρ) = ln(ρ |ds/dρ|)");
  // the stations in arc-length order, one branch per stretch of monotone ρ: where ln ρ turns
  // back, a curvature extremum (left out, ds / d ln ρ infinite there) lies between two stations
  let d = "", dir = 0;
  for (let i = 0; i < xs.length; i++) {
    if (!ok(xs[i]) || !ok(ys[i])) continue;
    const step = i > 0 ? Math.sign(xs[i] - xs[i - 1]) : 0;
    const turn = step !== 0 && dir !== 0 && step !== dir;
    if (step !== 0) dir = step;
    d += (!d || turn ? "M" : "L") + X(xs[i]).toFixed(1) + " " + Y(ys[i]).toFixed(1);
    if (turn) dir = 0;
  }
  svgEl("path", { d, class: "g-line current", id: "graph-lcg" }, gsvg);
  for (let i = 0; i < xs.length; i += 4) if (ok(xs[i]) && ok(ys[i])) svgEl("circle", { cx: X(xs[i]), cy: Y(ys[i]), r: 1.8, class: "g-knot" }, gsvg);
  const lines = [];
  if (ok(data.alpha)) {
    const a = Math.min(...xs.filter(ok)), b = Math.max(...xs.filter(ok));
    svgEl("path", { d: `M${X(a).toFixed(1)} ${Y(lineY(data, a)).toFixed(1)}L${X(b).toFixed(1)} ${Y(lineY(data, b)).toFixed(1)}`,
      class: "g-fit", id: "graph-lcg-fit" }, gsvg);
    lines.push(["lcg-alpha", `α = ${fmt(data.alpha, 3)}`, "#111827"]);
  } else lines.push(["lcg-alpha", "α = – (ln ρ does not vary)", "#111827"]);
  if (tl) {
    const a = tl.log_rho_start, b = tl.log_rho_end;
    svgEl("path", { d: `M${X(a).toFixed(1)} ${Y(lineY(tl, a)).toFixed(1)}L${X(b).toFixed(1)} ${Y(lineY(tl, b)).toFixed(1)}`,
      class: "g-line target", id: "graph-lcg-target" }, gsvg);
    lines.push(["lcg-target-alpha", `target α = ${fmt(tl.alpha, 3)}`, "var(--target)"]);
    legend.push(swatch("border-color:var(--target)", "dashed"), "log-aesthetic target");
  }
  lines.forEach(([id, s, colour], k) => {
    const el = text({ x: MARGIN.l + 4, y: MARGIN.t + 30 + 16 * k }, s, id);
    el.setAttribute("style", `fill:${colour};font-size:13px;font-weight:600`);
  });
  $("graph-legend").replaceChildren(...legend);
}
