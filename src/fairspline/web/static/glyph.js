// fairspline editor: a glyph of a font — open one (the server lists a font's glyphs and cuts
// the chosen glyph's contours at their corner nodes into smooth runs), edit and fair its runs
// one at a time as the editor's curve (the other runs drawn beside it), fair them all, and
// write the glyph back into a copy of the font (fairspline.web.glyphs).
import { api, guiWords, post } from "/static/api.js";
import { evaluate, makeCurve, sample } from "/static/curvemath.js";
import { endCompare, setTolerance } from "/static/fair.js";
import { loadDesign, saveAs } from "/static/files.js";
import { state } from "/static/state.js";
import { $, fmt, h, readNumber, setStatus, svgEl } from "/static/util.js";
import { drawAll, fitView, toScreen } from "/static/view.js";

// The part of the glyph tolerance the runs may be faired within: the rest is for the Bézier
// output, TrueType's quadratics and a binary font's integer grid (fairspline.web.glyphs.fair_tolerance).
export function fairTolerance(tol) {
  const { fair_share: share, fair_offset: offset } = state.glyph.info;
  return Math.max(share * tol - offset, 0.05 * tol);
}

async function base64Of(f) {
  const bytes = new Uint8Array(await f.arrayBuffer());
  let bin = "";
  for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(bin);
}

const upload = () => ({ filename: state.font.filename, content_base64: state.font.content });
const label = (g) => `${g.name}${g.unicodes.length ? "  U+" + g.unicodes[0].toString(16).toUpperCase().padStart(4, "0") : ""}  · ${g.contours} contour${g.contours === 1 ? "" : "s"}${g.components ? ` + ${g.components} component${g.components === 1 ? "" : "s"}` : ""}`;

// Open a font file: list its glyphs; the first character with contours is opened.
export async function openFontFile(f) {
  try {
    const content = await base64Of(f);
    const out = await api("/api/font/glyphs", { filename: f.name, content_base64: content });
    state.font = { filename: f.name, content, kind: out.kind, upm: out.units_per_em, glyphs: out.glyphs };
    const sel = $("glyph-select");
    sel.replaceChildren(...out.glyphs.map((g) => h("option", { value: g.name }, label(g))));
    $("glyph-panel").hidden = false;
    $("glyph-font").textContent = `${f.name} · ${out.kind.toUpperCase()} · ${out.units_per_em} units/em · ${out.total} glyphs${out.truncated ? " (first listed)" : ""}`;
    // the first character with contours (.notdef is a box of lines)
    const first = out.glyphs.find((g) => g.contours > 0 && g.unicodes.length) || out.glyphs.find((g) => g.contours > 0);
    if (first) { sel.value = first.name; await openGlyph(first.name); }
    else setStatus(`${f.name}: no glyph has contours`, true);
  } catch (e) { setStatus(`font: ${e.message}`, true); }
}

// Open glyph `name` of the open font: its runs, the first curved one as the editor's curve.
export async function openGlyph(name) {
  try {
    const out = await api("/api/font/glyph", Object.assign(upload(), { glyph: name }));
    const runs = out.runs.map((r) => ({ kind: r.kind, contour: r.contour, closed: r.closed, doc: r.curve || null, points: r.points || null }));
    state.glyph = { name, info: out, runs, active: -1, report: null };
    $("glyph-tolerance").value = String(+out.tolerance.toPrecision(3));
    setTolerance(out.fair_tolerance, state.font.upm);  // the fair share, meant for this font's size
    $("fair-ends").value = "G1";   // corner nodes and their tangents stay
    $("glyph-report").textContent = "";
    fillRuns();
    const k = runs.findIndex((r) => r.kind === "curve");
    if (k >= 0) activateRun(k, true);
    else { fitView(); drawAll(); }   // lines only: shown, nothing to fair
    setStatus(`glyph ${name}: ${out.contours} contours, ${runs.filter((r) => r.kind === "curve").length} smooth runs, ${runs.filter((r) => r.kind === "line").length} lines`);
  } catch (e) { setStatus(`glyph: ${e.message}`, true); }
}

function fillRuns() {
  const { runs } = state.glyph;
  const opts = [];
  runs.forEach((r, k) => {
    if (r.kind !== "curve") return;
    opts.push(h("option", { value: k }, `run ${k + 1} · contour ${r.contour + 1}${r.closed ? " (closed)" : ""}`));
  });
  $("glyph-run").replaceChildren(...opts);
}

// The editor's curve is the active run: keep its latest version (accepted fairings, drags).
export function syncActive() {
  const g = state.glyph;
  if (!g || g.active < 0) return;
  const doc = state.design.curve || (state.current && state.current.doc);
  if (doc) g.runs[g.active].doc = doc;
}

export function activateRun(k, fit = false) {
  const g = state.glyph;
  if (!g || !g.runs[k] || g.runs[k].kind !== "curve") return;
  if (state.compare) endCompare(false);
  syncActive();
  g.active = k;
  $("glyph-run").value = String(k);
  const doc = g.runs[k].doc;
  const c = makeCurve(doc);
  const pts = c.breaks.map((t) => evaluate(c, t, 0)[0]);
  loadDesign({ name: `${g.name}-run${k + 1}`, points: pts, method: "natural", closed: g.runs[k].closed, target: null,
    curve: doc, curveLabel: `glyph ${g.name}, run ${k + 1}`, keepGlyph: true, fitGlyph: fit });
}

// The glyph's extent (font units): its bounds, the baseline and the advance width.
export function glyphBox() {
  const g = state.glyph;
  if (!g) return null;
  const [x0, y0, x1, y1] = g.info.bounds;
  return [Math.min(x0, 0), Math.min(y0, 0), Math.max(x1, g.info.width || x1), y1];
}

// The other runs, the baseline and the advance width, under the active run.
export function drawGlyph() {
  const layer = $("layer-glyph");
  layer.replaceChildren();
  const g = state.glyph;
  if (!g) return;
  const [bx0, , bx1, by1] = glyphBox();
  const line = (x0, y0, x1, y1, cls) => {
    const [a, b] = toScreen(x0, y0), [c, d] = toScreen(x1, y1);
    svgEl("path", { d: `M${a.toFixed(1)},${b.toFixed(1)}L${c.toFixed(1)},${d.toFixed(1)}`, class: cls }, layer);
  };
  const pad = 0.05 * (bx1 - bx0);
  line(bx0 - pad, 0, bx1 + pad, 0, "glyph-metric");
  line(0, 0, 0, by1, "glyph-metric");
  if (g.info.width) line(g.info.width, 0, g.info.width, by1, "glyph-metric");
  g.runs.forEach((r, k) => {
    if (k === g.active) return;
    let d;
    if (r.kind === "line") {
      const [a, b] = toScreen(...r.points[0]), [c, e] = toScreen(...r.points[1]);
      d = `M${a.toFixed(1)},${b.toFixed(1)}L${c.toFixed(1)},${e.toFixed(1)}`;
    } else {
      if (!r.samples || r.samplesOf !== r.doc) { r.samples = sample(makeCurve(r.doc), 200); r.samplesOf = r.doc; }
      const s = r.samples;
      const parts = [];
      for (let i = 0; i < s.m; i++) { const [x, y] = toScreen(s.x[i], s.y[i]); parts.push(`${i ? "L" : "M"}${x.toFixed(1)},${y.toFixed(1)}`); }
      d = parts.join("");
    }
    const p = svgEl("path", { d, class: r.kind === "line" ? "glyph-line" : "glyph-run", "data-run": k }, layer);
    if (r.faired) p.classList.add("faired");
  });
}

// Fair every smooth run within the fairing share of the glyph tolerance, one after another.
async function fairAll() {
  const g = state.glyph;
  if (!g || state.fairJob) return;
  const tol = readNumber("glyph-tolerance", "Glyph tolerance", { positive: true });
  if (tol === undefined) return;
  if (state.compare) endCompare(false);
  syncActive();
  const curved = g.runs.map((r, k) => [r, k]).filter(([r]) => r.kind === "curve");
  const btn = $("btn-glyph-fair");
  btn.disabled = true;
  let done = 0;
  try {
    for (const [r] of curved) {
      $("glyph-report").textContent = `fairing run ${done + 1} of ${curved.length}…`;
      const out = await api("/api/fair", { curve: r.doc, target: "auto", tolerance: fairTolerance(tol), ends: "G1",
        stream: false, max_iterations: 60 });
      r.doc = out.curve; r.faired = true;
      done++;
    }
    $("glyph-report").textContent = `${done} runs faired within ${fmt(fairTolerance(tol), 3)} font units`;
    const k = g.active;
    g.active = -1;
    activateRun(k);
    setStatus(`glyph ${g.name}: ${done} runs faired`);
  } catch (e) {
    $("glyph-report").textContent = `fairing stopped at run ${done + 1}: ${e.message}`;
    setStatus(`fair glyph: ${e.message}`, true);
  } finally { btn.disabled = false; }
}

// Write the glyph back: the server converts the runs (or fairs the glyph itself) into a copy of the font.
async function exportGlyph() {
  const g = state.glyph;
  if (!g) return;
  const tol = readNumber("glyph-tolerance", "Glyph tolerance", { positive: true });
  if (tol === undefined) return;
  if (state.compare) endCompare(false);
  syncActive();
  const mode = $("glyph-mode").value, format = $("glyph-format").value;
  const body = Object.assign(upload(), { glyph: g.name, tolerance: tol, mode, format });
  if (mode === "curves") body.curves = g.runs.map((r) => (r.kind === "curve" ? r.doc : null));
  try {
    $("glyph-report").textContent = "writing…";
    const res = await post("/api/font/export", body);
    if (!res.ok) {
      let msg = `${res.status}`;
      try { msg = guiWords((await res.json()).detail || msg); } catch (e) { /* not JSON */ }
      throw new Error(msg);
    }
    const cd = res.headers.get("Content-Disposition") || "";
    const name = (/filename="([^"]+)"/.exec(cd) || [])[1] || "font";
    const report = JSON.parse(res.headers.get("X-Fairspline-Report") || "{}");
    g.report = report;
    saveAs(await res.blob(), name);
    $("glyph-report").replaceChildren(`${name}: max deviation `, h("b", { id: "glyph-deviation" }, fmt(report.max_deviation, 3)),
      ` font units (tolerance ${fmt(report.tolerance, 3)}) · on-curve nodes ${report.nodes_before} → ${report.nodes_written ?? report.nodes_after}`);
    setStatus(`exported ${name}`);
  } catch (e) {
    $("glyph-report").textContent = `export: ${e.message}`;
    setStatus(`glyph export: ${e.message}`, true);
  }
}

export function wireGlyph() {
  $("file-font").addEventListener("change", (ev) => {
    const f = ev.target.files[0];
    ev.target.value = "";
    if (f) openFontFile(f);
  });
  $("glyph-select").addEventListener("change", (ev) => openGlyph(ev.target.value));
  $("glyph-run").addEventListener("change", (ev) => activateRun(+ev.target.value));
  $("btn-glyph-fair").addEventListener("click", fairAll);
  $("glyph-tolerance").addEventListener("change", () => {
    const tol = readNumber("glyph-tolerance", "Glyph tolerance", { positive: true });
    if (state.glyph && tol) setTolerance(fairTolerance(tol), state.font.upm);
  });
  $("btn-glyph-export").addEventListener("click", exportGlyph);
  // a click on another run makes it the editor's curve (before the view's own pointer handling)
  $("layer-glyph").addEventListener("pointerdown", (ev) => {
    const k = ev.target.dataset && ev.target.dataset.run;
    if (k === undefined || ev.button !== 0) return;
    ev.stopPropagation(); ev.preventDefault();
    activateRun(+k);
  });
  $("btn-glyph-close").addEventListener("click", () => {
    syncActive();
    state.glyph = null; state.font = null;
    $("glyph-panel").hidden = true;
    drawAll();
    fitView();
  });
}
