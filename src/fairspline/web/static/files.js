// fairspline editor: designs and files — opening a design, the example, saving, exporting
// the curve (through the server's real writers) and importing points or curves.
import { api, download } from "/static/api.js";
import { evaluate, makeCurve } from "/static/curvemath.js";
import { initGradients } from "/static/editing.js";
import { adoptTolerance, showToleranceScale } from "/static/fair.js";
import { regenerate } from "/static/generation.js";
import { pushHistory } from "/static/history.js";
import { showTargetError, syncControls } from "/static/panels.js";
import { state } from "/static/state.js";
import { $, clone, setStatus } from "/static/util.js";
import { autoScales, drawAll, fitView } from "/static/view.js";

const oneOf = (value, allowed, fallback) => (allowed.includes(value) ? value : fallback);

// Open a design document (as "Save design" writes it) and fit the view to its curve.
export function loadDesign(doc) {
  const { design } = state;
  // a glyph's run keeps the glyph open (glyph.js); any other design closes it
  if (!doc.keepGlyph) state.glyph = null;
  design.name = doc.name || "untitled";
  design.points = doc.points.map((p) => p.map(Number));  // [x, y], or [x, y, z] for a space curve
  design.method = oneOf(doc.method, ["natural", "gradients", "fit"], "natural");
  design.gradIndexSpec = doc.gradIndexSpec || "0, 1, -2, -1";
  design.parametrization = oneOf(doc.parametrization, ["uniform", "chord", "centripetal"], "chord");
  design.closed = !!doc.closed;
  design.grads = doc.grads || [];
  design.fitGrads = doc.fitGrads || [];
  design.target = doc.target || null;
  design.torsion = doc.torsion || null;
  design.curve = doc.curve || null;
  design.curveLabel = doc.curveLabel || (doc.curve ? "modified curve" : null);
  Object.assign(state, { compare: null, current: null, targetInfo: null, selected: null });
  state.requests.target++;
  showTargetError();
  $("btn-accept").hidden = true; $("btn-revert").hidden = true; $("fair-log").textContent = "";
  syncControls();
  const needs = (design.method === "gradients" && design.grads.length !== 4) ||
    (design.method === "fit" && design.fitGrads.length !== design.points.length);
  const afterFirst = async () => {
    if (needs) { initGradients(); await regenerate(); }
    if (!doc.keepGlyph || doc.fitGlyph) fitView();
    // a curve of another size: the tolerance field starts again from its size (a glyph's run
    // keeps the glyph's)
    if (!doc.keepGlyph) adoptTolerance(); else showToleranceScale();
    autoScales(); drawAll();
  };
  const method = design.method;
  if (needs) design.method = "natural";   // gradients start from the natural curve's derivatives
  regenerate().then(() => { design.method = method; afterFirst(); });
}

export async function loadExample() {
  const res = await fetch("/api/example");
  const ex = await res.json();
  loadDesign({ name: ex.name, points: ex.points, method: ex.method || "natural", target: ex.target || null });
}

function newDesign() {
  pushHistory();
  Object.assign(state.design, { name: "untitled", points: [[0, 0], [10, 6], [20, 4]], method: "natural", target: null, torsion: null, curve: null, grads: [], fitGrads: [], closed: false, parametrization: "chord" });
  loadDesign(clone(state.design));
}

export function saveAs(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

async function exportCurve() {
  if (!state.current) return;
  const format = $("export-format").value;
  try {
    const { blob, name } = await download("/api/export", {
      // an SVG carries the curvature comb when the comb is shown
      curve: state.current.doc, format, comb: format === "svg" && $("show-comb").checked,
      filename: state.design.name.replace(/[^A-Za-z0-9_.\- ]/g, "_") || "curve",
    }, `curve.${format}`);
    saveAs(blob, name);
    setStatus(`exported ${name}`);
  } catch (e) { setStatus(`export: ${e.message}`, true); }
}

function saveDesign() {
  const doc = Object.assign({ format: "fairspline.design", version: 1 }, clone(state.design));
  if (state.targetInfo && state.targetInfo.target) doc.target_document = state.targetInfo.target;
  saveAs(new Blob([JSON.stringify(doc, null, 1)], { type: "application/json" }), "design.json");
}

// The file chosen in a file input (and clear the input, so the same file can be chosen again).
function takeFile(ev) {
  const f = ev.target.files[0];
  ev.target.value = "";
  return f;
}

async function openDesignFile(ev) {
  const f = takeFile(ev);
  if (!f) return;
  try {
    const doc = JSON.parse(await f.text());
    if (doc.format !== "fairspline.design") throw new Error(`format must be 'fairspline.design'; got ${JSON.stringify(doc.format)}`);
    pushHistory();
    loadDesign(doc);
  } catch (e) { setStatus(`load: ${e.message}`, true); }
}

async function base64Of(f) {
  const bytes = new Uint8Array(await f.arrayBuffer());
  let bin = "";
  for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(bin);
}

// The design an imported file opens as: its points (with gradients: points with gradients),
// or a curve file's curve, kept as it is, with its knots' points as the given points.
function importedDesign(out, name) {
  if (out.kind === "design") return out.design;
  if (out.kind === "points") {
    const hasAll = out.gradients && out.gradients.every((g) => g);
    return { name, points: out.points, method: hasAll ? "fit" : "natural", fitGrads: hasAll ? out.gradients : [],
      closed: !!out.closed && !hasAll, target: null, curve: null,
      // the knots the file's gradients are dR/dt for, when it names them (else chord length)
      parametrization: out.parametrization || "chord" };
  }
  const c = makeCurve(out.curve);
  const pts = c.breaks.map((t) => evaluate(c, t, 0)[0]);
  return { name, points: pts, method: "natural", target: null, curve: out.curve, curveLabel: `imported ${name}` };
}

async function importFile(ev) {
  const f = takeFile(ev);
  if (f) await importFileObject(f);
}

// Import a chosen or dropped file: points (JSON, CSV, .dat) or a curve in any readable format.
export async function importFileObject(f) {
  try {
    const out = await api("/api/import", { filename: f.name, content_base64: await base64Of(f) });
    pushHistory();
    loadDesign(importedDesign(out, f.name));
    setStatus(`imported ${f.name}`);
  } catch (e) { setStatus(`import: ${e.message}`, true); }
}

export function wireFiles() {
  $("btn-example").addEventListener("click", () => { pushHistory(); loadExample(); });
  $("btn-new").addEventListener("click", newDesign);
  $("btn-export").addEventListener("click", exportCurve);
  $("btn-save").addEventListener("click", saveDesign);
  $("file-design").addEventListener("change", openDesignFile);
  $("file-import").addEventListener("change", importFile);
}
