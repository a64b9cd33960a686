// fairspline editor: the distribution graph as an editor.  Handles on the κ (or ρ) graph bend
// the target locally: the target is a free-form one (targets.from_samples) at dense stations,
// the curve's own curvature distribution with a smooth bump added around the dragged handle,
// reaching zero at the neighbouring handles — everywhere else (the leading-edge peak of an
// airfoil, say) the target stays what the curve has.  The handles sit where the distribution
// needs them: at the ends, its extrema and inflections, and spread evenly between.  Every
// change fairs the curve the drag started from toward that target, within the tolerance on
// screen (the one Tolerance field), streams it, and cancels the run before it.
import { streamEvents } from "/static/api.js";
import { makeCurve, sample } from "/static/curvemath.js";
import { markFairStale, readTolerance, showResult } from "/static/fair.js";
import { isSpace, spaceSamples } from "/static/samples.js";
import { pushHistory } from "/static/history.js";
import { scheduleAnalysis, showTargetError, syncControls, torsionDocument } from "/static/panels.js";
import { state } from "/static/state.js";
import { $ } from "/static/util.js";
import { drawAll, stationCount } from "/static/view.js";

export const HANDLES = 7;        // the torsion graph's handles
export const MAX_HANDLES = 12;   // the κ graph's handles, at most
const MAX_GAP = 1 / 8;           // evenly spread handles until no two are farther apart in s̄
const MIN_GAP = 0.02;            // features closer than this in s̄ share one handle
const PROMINENCE = 0.05;         // an extremum gets a handle when it stands out by 5 % of the κ range
const DENSE = 1001;              // stations of the curve's own distribution (planar curves)
const gsvg = $("graph-svg");
const tsvg = $("graph-tau-svg");  // a space curve's torsion graph: handles of a drawn torsion target

// Linear interpolation of (xs, ys) at x (xs increasing; ends held); binary search.
export function interp(xs, ys, x) {
  const n = xs.length;
  if (x <= xs[0]) return ys[0];
  if (x >= xs[n - 1]) return ys[n - 1];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (xs[mid] <= x) lo = mid; else hi = mid; }
  const w = xs[hi] - xs[lo];
  return w > 0 ? ys[lo] + ((x - xs[lo]) / w) * (ys[hi] - ys[lo]) : ys[hi];
}

// The curve's own curvature distribution {s, k} (s̄ in [0, 1], signed κ; a space curve's
// unsigned κ at its display stations), cached per curve entry.
const own = new WeakMap();
export function ownDistribution(entry) {
  let d = own.get(entry);
  if (d) return d;
  const smp = isSpace(entry.doc) || !entry.c ? entry.samples : sample(entry.c, Math.max(DENSE, entry.samples.m));
  const L = smp.perimeter || smp.s[smp.m - 1] || 1;
  d = { s: Array.from(smp.s, (v) => Math.min(1, Math.max(0, v / L))), k: Array.from(smp.kappa) };
  d.s[0] = 0; d.s[d.s.length - 1] = 1;
  own.set(entry, d);
  return d;
}

// Handle stations (s̄, increasing) for the distribution (s, k): both ends; the extrema that
// stand out (prominence at least PROMINENCE of the range), the most prominent first; the
// inflections (sign changes of κ); then the widest gaps split until none is wider than MAX_GAP;
// at most MAX_HANDLES, no two features within MIN_GAP.
export function placeHandles(s, k) {
  const n = s.length;
  let lo = Infinity, hi = -Infinity, big = 0;
  for (const v of k) { lo = Math.min(lo, v); hi = Math.max(hi, v); big = Math.max(big, Math.abs(v)); }
  const range = hi - lo;
  const cand = [];
  if (range > 0) {
    for (let i = 1; i < n - 1; i++) {
      const up = k[i] > k[i - 1] && k[i] >= k[i + 1], down = k[i] < k[i - 1] && k[i] <= k[i + 1];
      if (!up && !down) continue;
      const sg = up ? 1 : -1;
      // prominence: the smaller of the drops to the lowest value on either side before a higher one
      let left = k[i], right = k[i];
      for (let j = i - 1; j >= 0 && sg * k[j] <= sg * k[i]; j--) left = sg > 0 ? Math.min(left, k[j]) : Math.max(left, k[j]);
      for (let j = i + 1; j < n && sg * k[j] <= sg * k[i]; j++) right = sg > 0 ? Math.min(right, k[j]) : Math.max(right, k[j]);
      const prom = Math.min(Math.abs(k[i] - left), Math.abs(k[i] - right));
      if (prom >= PROMINENCE * range) cand.push({ s: s[i], p: 1 + prom / range });
    }
    const zero = 1e-6 * big;
    let last = -1;  // the last station of a definite sign
    for (let i = 0; i < n; i++) {
      if (Math.abs(k[i]) <= zero) continue;
      if (last >= 0 && Math.sign(k[i]) !== Math.sign(k[last])) {
        const a = Math.abs(k[last]), b = Math.abs(k[i]);
        cand.push({ s: s[last] + (a / (a + b)) * (s[i] - s[last]), p: 1 });
      }
      last = i;
    }
  }
  cand.sort((a, b) => b.p - a.p);
  const hs = [0, 1];
  for (const c of cand) {
    if (hs.length >= MAX_HANDLES) break;
    if (hs.every((h) => Math.abs(h - c.s) >= MIN_GAP)) hs.push(c.s);
  }
  hs.sort((a, b) => a - b);
  while (hs.length < MAX_HANDLES) {
    let w = 0, at = -1;
    for (let i = 1; i < hs.length; i++) if (hs[i] - hs[i - 1] > w) { w = hs[i] - hs[i - 1]; at = i; }
    if (w <= MAX_GAP) break;
    hs.splice(at, 0, 0.5 * (hs[at - 1] + hs[at]));
  }
  return hs;
}

// The weight of the bump of handle j (stations hs) at s̄: 1 at the handle, falling as a raised
// cosine to 0 at the neighbouring handles (an end handle's bump holds 1 to its end).
export function bumpWeight(hs, j, x) {
  const h = hs[j];
  if (x === h) return 1;
  const nb = x < h ? (j > 0 ? hs[j - 1] : null) : (j < hs.length - 1 ? hs[j + 1] : null);
  if (nb === null) return 1;
  const u = (x - h) / (nb - h);
  return u >= 1 ? 0 : 0.5 * (1 + Math.cos(Math.PI * u));
}

// The target with handle j moved to curvature `want`: base (the distribution at the start of the
// drag, {s, k}) with the bump scaled to reach `want` at the handle.  Where the base keeps one sign
// over the bump and the handle is not small beside it (a peak, the flank of one), the bump scales
// the base (its shape, a peak's width, stays); elsewhere (near an inflection, a flat run) it is
// added.
export function bend(base, hs, j, want) {
  const { s, k } = base;
  const at = interp(s, k, hs[j]);
  const w = s.map((x) => bumpWeight(hs, j, x));
  let pos = false, neg = false, peak = 0;
  for (let i = 0; i < s.length; i++) {
    if (w[i] <= 0) continue;
    if (k[i] > 0) pos = true; else if (k[i] < 0) neg = true;
    peak = Math.max(peak, Math.abs(k[i]) * w[i]);
  }
  const scale = at !== 0 && !(pos && neg) && Math.abs(at) >= 0.5 * peak;
  const values = scale ? k.map((v, i) => v * (1 + (want / at - 1) * w[i])) : k.map((v, i) => v + (want - at) * w[i]);
  return { kind: "samples", space: "curvature", s: s.slice(), values, handles: hs.slice() };
}

// The distribution the handles sit on, {s, k} in curvature: a drawn target's stations, or the
// curve's own.
function baseDistribution() {
  const t = state.design.target;
  if (t && t.kind === "samples" && t.s && t.s.length >= 2) {
    if (t.space !== "radius") return { s: t.s, k: t.values };
    return { s: t.s, k: t.values.map((r) => 1 / r) };
  }
  return state.current ? ownDistribution(state.current) : null;
}

// The handles shown on the graph: [{s, v}] in the graph's quantity (κ, ρ or κ on the symmetric-log
// axis), or [] when none apply (the log curvature graph).
export function graphHandles() {
  const t = state.design.target, info = state.targetInfo, q = $("graph-quantity").value;
  const map = q === "symlog" ? state.graphMap : null;
  if (!t || !info || !info.s_bar || !(q === "curvature" || q === "radius" || map)) return [];
  const base = baseDistribution();
  if (!base) return [];
  let hs = t.kind === "samples" && t.handles && t.handles.length >= 2 ? t.handles : null;
  if (!hs) hs = base.handles || (base.handles = placeHandles(base.s, base.k));  // once per distribution
  return hs.map((s) => { const k = interp(base.s, base.k, s); return { s, v: q === "radius" ? 1 / k : map ? map.f(k) : k }; });
}

// A drawn target from the curve's own distribution with handles placed on it (Family: "Drawn
// on the graph").
export function drawnTarget(entry) {
  const d = ownDistribution(entry);
  return { kind: "samples", space: "curvature", s: d.s.slice(), values: d.k.slice(), handles: placeHandles(d.s, d.k) };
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

// The target line follows the handles at once, at the target's own stations (a narrow peak is
// drawn as it is); the error figures come with the fair's result.
function showLocalTarget(t) {
  const k = t.space === "curvature" ? t.values : t.values.map((r) => 1 / r);
  state.targetInfo = Object.assign({}, state.targetInfo, {
    target: liveDocument(),
    s_bar: t.s,
    curvature: k,
    radius: k.map((v) => 1 / v),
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

// Fair the curve the drag started from toward the handles' target, within the tolerance field's
// distance of it (so the bound holds however many changes follow), cancelling any run before.
async function liveFair() {
  const doc = liveDocument();
  if (!doc || !state.current) return;
  cancelRun();
  const tol = readTolerance();
  if (tol === undefined) return;
  const from = state.graphEdit ? state.graphEdit.original : state.current;
  const t = state.design.target;
  const stations = t && t.kind === "samples" ? Math.min(2001, Math.max(201, t.s.length)) : 201;
  const body = { curve: from.doc, target: doc, ends: $("fair-ends").value, max_iterations: 40, stream: true, tolerance: tol, samples: stations };
  // the given points count against the tolerance when the curve was made from them
  if (!state.design.curve && state.design.points.length) body.points = state.design.points;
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
  const base = baseDistribution();
  const hs = graphHandles().map((h) => h.s);
  if (!base || !hs.length) return;
  // the target becomes the distribution the handles sit on (the curve's own, or the drawn one)
  // at the first move, not at the press: a click that moves nothing leaves no undo step
  const start = { s: base.s.slice(), k: base.k.slice() };
  // the curve before the first change is the one Revert goes back to and the tolerance holds to
  const original = state.compare ? state.compare.original : state.current;
  state.graphEdit = { k: +k, original, base: start, hs, q: $("graph-quantity").value, moved: false };
  gsvg.setPointerCapture(ev.pointerId);
  ev.preventDefault();
}

// The first move of a handle: one undo step, and the target becomes the distribution bent.
function beginBend(d) {
  pushHistory();
  state.design.target = { kind: "samples", space: "curvature", s: d.base.s.slice(), values: d.base.k.slice(), handles: d.hs };
  d.moved = true;
  syncControls();
}

function onMove(ev) {
  const d = state.graphEdit;
  if (!d || d.k === null || d.torsion || !d.base) return;
  const v = valueAt(ev.clientY);
  // the graph's quantity back to curvature (on the symmetric-log axis a drag is a relative change)
  const want = d.q === "radius" ? 1 / v : d.q === "symlog" && state.graphMap ? state.graphMap.inv(v) : v;
  if (!Number.isFinite(want)) return;
  if (!d.moved) beginBend(d);
  const t = bend(d.base, d.hs, d.k, want);
  state.design.target = t;
  state.metrics.graphEdit.push({ kind: "move", t: performance.now() });
  markFairStale();
  showLocalTarget(t);
  drawAll();
  liveFair();
}

function onUp() {
  const d = state.graphEdit;
  if (!d) return;
  if (!d.torsion && !d.moved) state.graphEdit = null;  // a click: nothing changed
  else d.k = null;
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
