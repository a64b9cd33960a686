// fairspline editor: the distribution graph — radius or curvature against arc length, for the
// current curve, the target and (while comparing) the original curve; for a space curve also the
// torsion graph tau(s) below it.
import { state } from "/static/state.js";
import { graphHandles, interp } from "/static/targetedit.js";
import { drawLcg } from "/static/lcg.js";
import { $, fmt, niceStep, svgEl, swatch, tick } from "/static/util.js";

const gsvg = $("graph-svg");
const MARGIN = { l: 52, r: 10, t: 8, b: 26 };

// The y range: the curves' values between their 3rd and 97th percentiles (radii near the cap,
// e.g. at natural ends where kappa -> 0, would flatten everything else), and the target.
function valueRange(series, tgt, q, limit) {
  let lo = Infinity, hi = -Infinity;
  const ok = (v) => v !== null && Number.isFinite(v) && (q !== "radius" || Math.abs(v) < limit * 0.999);
  for (const se of series) {
    const vals = Array.from(se.v).filter(ok).sort((a, b) => a - b);
    if (!vals.length) continue;
    const a = vals[Math.floor(0.03 * (vals.length - 1))], b = vals[Math.ceil(0.97 * (vals.length - 1))];
    const w = b - a;
    lo = Math.min(lo, a - 0.25 * w); hi = Math.max(hi, b + 0.25 * w);
    if (q === "curvature") { lo = Math.min(lo, vals[0]); hi = Math.max(hi, vals[vals.length - 1]); }
  }
  if (tgt) for (const v of tgt.v) if (ok(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!(hi > lo)) { lo = (lo === Infinity ? 0 : lo) - 1; hi = lo + 2; }
  const pad = 0.08 * (hi - lo); lo -= pad; hi += pad;
  if (q === "curvature" || q === "torsion" || lo > 0) lo = Math.min(lo, 0);
  if (q === "torsion") hi = Math.max(hi, 0);
  return [lo, hi];
}

// Frame, grid lines and tick labels; round tick values: steps of 1, 2 or 5 x 10^k, about five.
function drawAxes(g, q, L, lo, hi, map = null) {
  const { W, H, X, Y, svg: gsvg } = g;
  const [s0, s1] = g.sRange || [0, 1];
  const { l: ml, r: mr, t: mt, b: mb } = MARGIN;
  svgEl("rect", { x: ml, y: mt, width: W - ml - mr, height: H - mt - mb, fill: "#fbfbfd", stroke: "#e5e7eb" }, gsvg);
  const text = (attrs, s) => { svgEl("text", { ...attrs, class: "g-text" }, gsvg).textContent = s; };
  const step = niceStep(hi - lo, 5);
  // on the symmetric-log axis the ticks are 0 and the decades ±10^k, at their mapped height
  const ticks = map ? symlogTicks(map, lo, hi) : [];
  if (!map) for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) ticks.push([v, tick(v, step)]);
  for (const [v, label] of ticks) {
    const y = Y(v);
    svgEl("line", { x1: ml, x2: W - mr, y1: y, y2: y, class: "grid" }, gsvg);
    text({ x: ml - 4, y: y + 4, "text-anchor": "end" }, label);
  }
  const sstep = niceStep(L * (s1 - s0), 5);
  for (let v = Math.ceil((s0 * L) / sstep - 1e-9) * sstep; v <= s1 * L * (1 + 1e-9); v += sstep) {
    const x = X(v / L);
    svgEl("line", { x1: x, x2: x, y1: mt, y2: H - mb, class: "grid" }, gsvg);
    text({ x, y: H - 10, "text-anchor": "middle" }, tick(v, sstep));
  }
  text({ x: W - mr - 4, y: mt + 12, "text-anchor": "end" }, `arc length s (perimeter ${fmt(L, 2)})`);
  if (lo < 0 && hi > 0) svgEl("line", { x1: ml, x2: W - mr, y1: Y(0), y2: Y(0), class: "axis" }, gsvg);
  text({ x: ml + 4, y: mt + 12 }, q === "radius" ? "ρ" : q === "symlog" ? "κ (symmetric log)" : q === "torsion" ? "τ" : "κ");
}

function drawLine(g, sBarAt, v, cls, n) {
  // a run of undefined values (a space curve's torsion where kappa counts as zero) breaks the line
  let d = "", gap = true;
  for (let i = 0; i < n; i++) {
    if (v[i] === null || !Number.isFinite(v[i])) { gap = true; continue; }
    d += (gap ? "M" : "L") + g.X(sBarAt(i)).toFixed(1) + " " + g.Y(v[i]).toFixed(1);
    gap = false;
  }
  svgEl("path", { d, class: `g-line ${cls}`, id: `${g.id}-${cls}` }, g.svg);
}

// Where the curve does not follow the target (with these knots and ends): the gap between the
// two drawn in red where the relative curvature error exceeds 2 %, and the largest written.
const REACH_RTOL = 0.02;
function drawReach(g, s, q, map) {
  const info = state.targetInfo;
  const limit = s.radiusLimit;
  let worst = 0, at = 0, d = "";
  for (let i = 0; i < s.m; i++) {
    const sb = s.s[i] / s.perimeter;
    const kh = interp(info.s_bar, info.curvature, sb);
    const err = Math.abs(s.kappa[i] - kh) / Math.max(Math.abs(kh), 1 / limit);
    if (err > worst) { worst = err; at = sb; }
    if (err > REACH_RTOL) {
      const a = q === "radius" ? s.radius[i] : map ? map.f(s.kappa[i]) : s.kappa[i];
      const b = q === "radius" ? interp(info.s_bar, info.radius, sb) : map ? map.f(kh) : kh;
      if (Number.isFinite(a) && Number.isFinite(b)) d += `M${g.X(sb).toFixed(1)} ${g.Y(a).toFixed(1)}V${g.Y(b).toFixed(1)}`;
    }
  }
  state.reach = { worst, at };
  if (d) svgEl("path", { d, class: "g-gap", id: "graph-unreached" }, g.svg);
}

function drawGraphLegend(tgt) {
  const parts = [swatch("background:var(--accent)"), state.compare ? "modified" : "curve"];
  if (tgt) parts.push(swatch("border-color:var(--target)", "dashed"), "target");
  if (state.compare) parts.push(swatch("background:var(--orig)"), "original");
  parts.push(swatch(null, "dot"), "knots");
  if (tgt && state.reach) {
    const { worst, at } = state.reach;
    const ok = worst <= REACH_RTOL;
    const el = document.createElement("span");
    el.id = "reachable";
    el.className = ok ? "reach-ok" : "reach-no";
    el.textContent = ok ? "target followed (curvature within 2 %)" : `not followed: up to ${(100 * worst).toFixed(1)} % at s̄ = ${at.toFixed(2)}`;
    parts.push(el);
  }
  $("graph-legend").replaceChildren(...parts);
}

// The symmetric-log map of the κ graph: linear within ±c, logarithmic beyond, so an airfoil's
// leading-edge spike and the rest of its curvature are both readable; c is the median |κ|.
export function symlog(kappa) {
  const a = Array.from(kappa, Math.abs).filter((v) => Number.isFinite(v) && v > 0).sort((x, y) => x - y);
  const c = a.length ? a[a.length >> 1] : 1;
  const f = (v) => (v === null || !Number.isFinite(v) ? v : Math.sign(v) * Math.log10(1 + Math.abs(v) / c));
  const inv = (u) => Math.sign(u) * c * (Math.pow(10, Math.abs(u)) - 1);
  return { c, f, inv };
}

function symlogTicks(map, lo, hi) {
  const out = [[0, "0"]];
  const top = Math.max(Math.abs(map.inv(lo)), Math.abs(map.inv(hi)));
  for (let k = Math.floor(Math.log10(map.c)); k <= Math.ceil(Math.log10(top || 1)); k++) {
    const v = Math.pow(10, k);
    const label = k >= -3 && k < 5 ? String(+v.toPrecision(1)) : `1e${k}`;
    for (const sgn of [1, -1]) {
      const u = map.f(sgn * v);
      if (u >= lo && u <= hi) out.push([u, sgn < 0 ? `−${label}` : label]);
    }
  }
  return out;
}

export function drawGraph() {
  // the size first: read after the old graph is removed it would force a layout on every redraw
  const r = gsvg.getBoundingClientRect();
  gsvg.replaceChildren();
  const { current, compare, targetInfo } = state;
  if (!current) return;
  const q = $("graph-quantity").value;
  if (q === "lcg") { state.graphGeometry = null; state.reach = null; drawLcg(gsvg, drawGraph); drawTorsionGraph(); return; }
  const map = q === "symlog" ? symlog(current.samples.kappa) : null;
  state.graphMap = map;
  const pick = (s) => (q === "radius" ? s.radius : map ? Array.from(s.kappa, map.f) : s.kappa);
  const series = [];
  if (compare) series.push({ s: compare.original.samples, cls: "original", v: pick(compare.original.samples) });
  series.push({ s: current.samples, cls: "current", v: pick(current.samples) });
  const tgt = targetInfo && targetInfo.s_bar && targetInfo.curvature ? {
    sBar: targetInfo.s_bar,
    v: q === "radius" ? targetInfo.radius : map ? targetInfo.curvature.map(map.f) : targetInfo.curvature,
  } : null;
  const zoom = state.graphZoom && state.graphZoom.q === q ? state.graphZoom : null;
  if (!zoom) state.graphZoom = null;
  const [lo, hi] = zoom ? [zoom.lo, zoom.hi] : valueRange(series, tgt, q === "symlog" ? "curvature" : q, current.samples.radiusLimit);
  const [s0, s1] = zoom ? [zoom.s0, zoom.s1] : [0, 1];
  const W = r.width, H = r.height;
  const g = {
    W, H, svg: gsvg, id: "graph", sRange: [s0, s1],
    X: (sb) => MARGIN.l + (sb - s0) / (s1 - s0) * (W - MARGIN.l - MARGIN.r),
    Y: (v) => MARGIN.t + (hi - Math.max(lo, Math.min(hi, v))) / (hi - lo) * (H - MARGIN.t - MARGIN.b),
  };
  state.graphGeometry = { g, lo, hi, s0, s1, q, pick, map };
  drawAxes(g, q, current.samples.perimeter, lo, hi, map);
  for (const se of series) drawLine(g, (i) => se.s.s[i] / se.s.perimeter, se.v, se.cls, se.s.m);
  if (tgt) drawLine(g, (i) => tgt.sBar[i], tgt.v, "target", tgt.sBar.length);
  // the gap to the target says something once a fairing has tried to close it; after automatic
  // fairing the target shown is the distribution the result reached, so there is no gap to show
  state.reach = null;
  if (tgt && compare && !compare.result.automatic) drawReach(g, current.samples, q, map);
  if (tgt) for (const [k, hd] of graphHandles().entries()) {
    svgEl("circle", { cx: g.X(hd.s).toFixed(1), cy: g.Y(hd.v).toFixed(1), r: 5.5, class: "g-handle", "data-gh": k }, gsvg);
  }
  drawGraphLegend(tgt);
  // knots on the current distribution
  const s = current.samples;
  for (const k of s.knots) {
    const sb = k.s / s.perimeter;
    const j = Math.min(s.m - 1, Math.max(0, Math.round(sb * (s.m - 1))));
    svgEl("circle", { cx: g.X(sb), cy: g.Y(pick(s)[j]), r: 2.5, class: "g-knot" }, gsvg);
  }
  if (zoom) clipToPlot(g, gsvg);
  drawGraphCursor();
  drawTorsionGraph();
}

// A zoomed graph: what lies outside the s range is cut at the frame (and the handles there
// take no pointer events); a note says how to get the whole graph back.
function clipToPlot(g, el) {
  const { W, H } = g;
  const cp = svgEl("clipPath", { id: "graph-clip" }, el);
  svgEl("rect", { x: MARGIN.l, y: MARGIN.t, width: W - MARGIN.l - MARGIN.r, height: H - MARGIN.t - MARGIN.b }, cp);
  for (const e of el.querySelectorAll(".g-line, .g-knot, .g-handle, .g-gap")) e.setAttribute("clip-path", "url(#graph-clip)");
  svgEl("text", { x: W - MARGIN.r - 4, y: H - MARGIN.b - 6, "text-anchor": "end", class: "g-text g-zoom-note", id: "graph-zoomed" }, el).textContent = "zoomed · double-click: whole graph";
}

// ------------------------------------------------------------------ readout and zoom
// The cursor (state.cursor = {sBar}): the arc-length position under the pointer on the graph,
// or of the curve point nearest the pointer in the curve view.  The graph shows a line there,
// the curve's value (and the target's) and s̄; the curve view marks the point (view.js).

// The station of samples `s` nearest to s̄ (the stations' s increase along the curve).
export function stationAt(s, sBar) {
  const want = sBar * s.perimeter;
  let a = 0, b = s.m - 1;
  while (b - a > 1) { const c = (a + b) >> 1; if (s.s[c] < want) a = c; else b = c; }
  return Math.abs(s.s[a] - want) <= Math.abs(s.s[b] - want) ? a : b;
}

const sig = (v) => (v === null || !Number.isFinite(v) ? "–" : Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(3) : String(+v.toPrecision(4)));

// What the readout says at s̄: [label, value] pairs of the quantity shown (κ itself on the
// symmetric-log axis), the curve's and, with a target, the target's.
export function readoutAt(sBar) {
  const { current, targetInfo } = state, geo = state.graphGeometry;
  if (!current || !geo) return null;
  const s = current.samples, j = stationAt(s, sBar), q = geo.q;
  const name = q === "radius" ? "ρ" : "κ";
  const own = q === "radius" ? s.radius[j] : s.kappa[j];
  const parts = [["s̄", sig(s.s[j] / s.perimeter)], ["s", sig(s.s[j])], [name, sig(own)]];
  if (targetInfo && targetInfo.s_bar && targetInfo.curvature) {
    parts.push([`target ${name}`, sig(interp(targetInfo.s_bar, q === "radius" ? targetInfo.radius : targetInfo.curvature, sBar))]);
  }
  return { j, parts, y: geo.pick(s)[j] };
}

export function drawGraphCursor() {
  const old = $("graph-cursor");
  if (old) old.remove();
  const geo = state.graphGeometry, cur = state.cursor;
  if (!geo || !cur || !state.current || cur.sBar < geo.s0 || cur.sBar > geo.s1) return;
  const ro = readoutAt(cur.sBar);
  if (!ro) return;
  const { g } = geo;
  const grp = svgEl("g", { id: "graph-cursor", class: "g-cursor" }, gsvg);
  const s = state.current.samples;
  const x = g.X(s.s[ro.j] / s.perimeter);
  svgEl("line", { x1: x, x2: x, y1: MARGIN.t, y2: g.H - MARGIN.b, class: "g-cursor-line" }, grp);
  if (Number.isFinite(ro.y)) svgEl("circle", { cx: x, cy: g.Y(ro.y), r: 4, class: "g-cursor-dot", id: "graph-cursor-dot" }, grp);
  const label = svgEl("text", { x: 0, y: MARGIN.t + 32, class: "g-readout", id: "graph-readout" }, grp);
  label.textContent = ro.parts.map(([k, v]) => `${k} ${v}`).join(" · ");
  // beside the line, on the side with room
  const w = label.getComputedTextLength();
  const right = x + 6 + w <= g.W - MARGIN.r;
  label.setAttribute("x", right ? x + 6 : Math.max(MARGIN.l + 2, x - 6 - w));
  const bg = svgEl("rect", { x: +label.getAttribute("x") - 3, y: MARGIN.t + 21, width: w + 6, height: 15, rx: 3, class: "g-readout-bg" }, grp);
  grp.insertBefore(bg, label);
}

// The cursor moved (on the graph or the curve): both views mark it.
let onCursor = () => {};
export function setCursor(sBar) {
  const next = sBar === null ? null : { sBar };
  if (!next && !state.cursor) return;
  state.cursor = next;
  drawGraphCursor();
  onCursor();
}

// s̄ and the graph's value at the pointer (page coordinates), or null outside the plot.
function graphAt(ev) {
  const geo = state.graphGeometry;
  if (!geo) return null;
  const r = gsvg.getBoundingClientRect(), { W, H } = geo.g;
  const x = ev.clientX - r.left, y = ev.clientY - r.top;
  const u = (x - MARGIN.l) / (W - MARGIN.l - MARGIN.r), w = (y - MARGIN.t) / (H - MARGIN.t - MARGIN.b);
  if (u < 0 || u > 1 || w < 0 || w > 1) return null;
  return { x, y, sBar: geo.s0 + u * (geo.s1 - geo.s0), v: geo.hi - w * (geo.hi - geo.lo) };
}

// The zoom of the graph's current view: [lo, hi] of the value axis and [s0, s1] of s̄.
function zoomTo(lo, hi, s0, s1) {
  const geo = state.graphGeometry;
  s0 = Math.max(0, s0); s1 = Math.min(1, s1);
  if (!(hi - lo > 1e-12 * Math.max(1, Math.abs(hi))) || !(s1 - s0 > 1e-6)) return;
  state.graphZoom = { q: geo.q, lo, hi, s0, s1 };
  drawGraph();
}

let box = null;  // a drag on the graph's background: {x0, y0, at0, rect}
function onGraphDown(ev) {
  if (ev.button !== 0 || (ev.target.dataset && (ev.target.dataset.gh !== undefined))) return;
  const at = graphAt(ev);
  if (!at) return;
  box = { x0: at.x, y0: at.y, at0: at, rect: null, id: ev.pointerId };
}

function onGraphMove(ev) {
  if (state.graphEdit && state.graphEdit.k !== null && state.graphEdit.k !== undefined) return;  // a handle is dragged
  const at = graphAt(ev);
  if (box) {
    const r = gsvg.getBoundingClientRect();
    const x = Math.max(MARGIN.l, Math.min(state.graphGeometry.g.W - MARGIN.r, ev.clientX - r.left));
    const y = Math.max(MARGIN.t, Math.min(state.graphGeometry.g.H - MARGIN.b, ev.clientY - r.top));
    if (!box.rect && Math.hypot(x - box.x0, y - box.y0) > 4) {
      box.rect = svgEl("rect", { class: "g-zoom-box", id: "graph-zoom-box" }, gsvg);
      gsvg.setPointerCapture(box.id);
    }
    if (box.rect) {
      Object.entries({ x: Math.min(x, box.x0), y: Math.min(y, box.y0), width: Math.abs(x - box.x0), height: Math.abs(y - box.y0) })
        .forEach(([k, v]) => box.rect.setAttribute(k, v));
    }
  }
  setCursor(at ? at.sBar : null);
}

function onGraphUp(ev) {
  const b = box;
  box = null;
  if (!b || !b.rect) return;
  b.rect.remove();
  const geo = state.graphGeometry, r = gsvg.getBoundingClientRect(), { W, H } = geo.g;
  const x = Math.max(MARGIN.l, Math.min(W - MARGIN.r, ev.clientX - r.left));
  const y = Math.max(MARGIN.t, Math.min(H - MARGIN.b, ev.clientY - r.top));
  const sOf = (px) => geo.s0 + ((px - MARGIN.l) / (W - MARGIN.l - MARGIN.r)) * (geo.s1 - geo.s0);
  const vOf = (py) => geo.hi - ((py - MARGIN.t) / (H - MARGIN.t - MARGIN.b)) * (geo.hi - geo.lo);
  // a box thin in one direction zooms the other only
  const wide = Math.abs(x - b.x0) > 4, tall = Math.abs(y - b.y0) > 4;
  zoomTo(tall ? vOf(Math.max(y, b.y0)) : geo.lo, tall ? vOf(Math.min(y, b.y0)) : geo.hi,
    wide ? sOf(Math.min(x, b.x0)) : geo.s0, wide ? sOf(Math.max(x, b.x0)) : geo.s1);
}

// The wheel zooms the value axis about the value under the pointer; with Shift (or a sideways
// wheel) the s range about the s̄ under it.
function onGraphWheel(ev) {
  const geo = state.graphGeometry, at = graphAt(ev);
  if (!geo || !at) return;
  ev.preventDefault();
  const sideways = ev.shiftKey || Math.abs(ev.deltaX) > Math.abs(ev.deltaY);
  const f = Math.exp((sideways && ev.deltaX ? ev.deltaX : ev.deltaY) * 0.0015);
  if (sideways) zoomTo(geo.lo, geo.hi, at.sBar - (at.sBar - geo.s0) * f, at.sBar + (geo.s1 - at.sBar) * f);
  else zoomTo(at.v - (at.v - geo.lo) * f, at.v + (geo.hi - at.v) * f, geo.s0, geo.s1);
}

export function resetGraphZoom() {
  if (!state.graphZoom) return;
  state.graphZoom = null;
  drawGraph();
}

// The graph's readout and zoom; `redrawCurveCursor` marks the cursor in the curve view.
export function wireGraph(redrawCurveCursor) {
  onCursor = redrawCurveCursor;
  gsvg.addEventListener("pointerdown", onGraphDown);
  gsvg.addEventListener("pointermove", onGraphMove);
  gsvg.addEventListener("pointerup", onGraphUp);
  gsvg.addEventListener("pointercancel", () => { if (box && box.rect) box.rect.remove(); box = null; });
  gsvg.addEventListener("pointerleave", () => { if (!box) setCursor(null); });
  gsvg.addEventListener("wheel", onGraphWheel, { passive: false });
  gsvg.addEventListener("dblclick", (ev) => { if (!(ev.target.dataset && ev.target.dataset.gh !== undefined)) resetGraphZoom(); });
}

// A space curve's torsion tau(s) (the library's sign: positive turning like a right-handed
// helix), with the original while comparing and the target's torsion when it has one.
function drawTorsionGraph() {
  const tsvg = $("graph-tau-svg");
  state.tauGeometry = null;
  const { current, compare, targetInfo } = state;
  if (!state.space || !current || current.samples.dim !== 3) { if (tsvg.firstChild) tsvg.replaceChildren(); return; }
  const r = tsvg.getBoundingClientRect();  // before the old graph goes: no forced layout
  tsvg.replaceChildren();
  const series = [];
  if (compare && compare.original.samples.dim === 3) series.push({ s: compare.original.samples, cls: "original", v: compare.original.samples.tau });
  series.push({ s: current.samples, cls: "current", v: current.samples.tau });
  const tgt = targetInfo && targetInfo.torsion && targetInfo.s_bar ? { sBar: targetInfo.s_bar, v: targetInfo.torsion } : null;
  // the 3rd to 97th percentiles (and the target): torsion spikes where kappa nears zero (natural
  // ends) would flatten the rest; they are drawn clipped at the frame
  const [lo, hi] = valueRange(series, tgt, "torsion", Infinity);
  const W = r.width, H = r.height;
  const g = {
    W, H, svg: tsvg, id: "graph-tau",
    X: (sb) => MARGIN.l + sb * (W - MARGIN.l - MARGIN.r),
    Y: (v) => MARGIN.t + (hi - Math.max(lo, Math.min(hi, v))) / (hi - lo) * (H - MARGIN.t - MARGIN.b),
  };
  state.tauGeometry = { g, lo, hi };
  const s = current.samples;
  drawAxes(g, "torsion", s.perimeter, lo, hi);
  for (const se of series) drawLine(g, (i) => se.s.s[i] / se.s.perimeter, se.v, se.cls, se.s.m);
  if (tgt) drawLine(g, (i) => tgt.sBar[i], tgt.v, "target", tgt.sBar.length);
  // the drawn torsion target's handles (targetedit.js drags them)
  const tor = state.design.torsion;
  if (tgt && tor && tor.kind === "samples") tor.s.forEach((sb, k) => {
    svgEl("circle", { cx: g.X(sb).toFixed(1), cy: g.Y(tor.values[k]).toFixed(1), r: 5.5, class: "g-handle", "data-th": k }, tsvg);
  });
  for (const k of s.knots) {
    const sb = k.s / s.perimeter;
    const j = Math.min(s.m - 1, Math.max(0, Math.round(sb * (s.m - 1))));
    if (Number.isFinite(s.tau[j])) svgEl("circle", { cx: g.X(sb), cy: g.Y(s.tau[j]), r: 2.5, class: "g-knot" }, tsvg);
  }
  const undefinedCount = Array.from(s.tau).filter((v) => !Number.isFinite(v)).length;
  const parts = [swatch("background:var(--accent)"), compare ? "modified" : "curve"];
  if (tgt) parts.push(swatch("border-color:var(--target)", "dashed"), "target");
  if (compare) parts.push(swatch("background:var(--orig)"), "original");
  parts.push(swatch(null, "dot"), "knots");
  if (undefinedCount) parts.push(`\u00a0 τ undefined (κ ≈ 0) at ${undefinedCount} stations`);
  $("graph-tau-legend").replaceChildren(...parts);
}

// The graph's box changes when the panels beside it grow (report rows, legend): redraw then.
export function watchGraphSize() {
  new ResizeObserver(() => {
    const r = gsvg.getBoundingClientRect(), key = `${r.width}x${r.height}`;
    if (key !== state.graphBox) { state.graphBox = key; drawGraph(); }
  }).observe(gsvg);
  new ResizeObserver(() => { if (state.space) drawGraph(); }).observe($("graph-tau-svg"));
  $("graph-quantity").addEventListener("change", drawGraph);
}
