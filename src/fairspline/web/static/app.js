// fairspline editor: the page's entry module.  The server solves (interpolate, fit, target,
// fair, export); curvemath.js samples the returned curve for the display, so the comb and
// graphs redraw without a second round trip.
//
// The editor's state is the one object of state.js; each module below draws or edits one part
// of the page and wires its own controls here.
import { deletePoint, showNumeric, wireEditing } from "/static/editing.js";
import { fairWithinTolerance, markFairStale, modify, wireFair } from "/static/fair.js";
import { importFileObject, loadExample, wireFiles } from "/static/files.js";
import { regenerate } from "/static/generation.js";
import { wireGlyph } from "/static/glyph.js";
import { watchGraphSize, wireGraph } from "/static/graph.js";
import { redo, undo, updateUndoButtons } from "/static/history.js";
import { syncControls, wireTargets } from "/static/panels.js";
import { state } from "/static/state.js";
import { $, h } from "/static/util.js";
import { wireTargetEdit } from "/static/targetedit.js";
import { drawAll, drawCurveCursor, fitView, shareInView, wireView } from "/static/view.js";

// Undo and redo restore a design snapshot: the controls show it and the curve is solved again;
// a curve restored mostly outside the view (e.g. the one before an import) is fitted to it.
function step(move) {
  if (move()) {
    markFairStale(); syncControls(); showNumeric();
    regenerate().then(() => { if (shareInView() < 0.5) fitView(); });
  }
}

const toggle = (id) => { $(id).checked = !$(id).checked; drawAll(); };

// The shortcuts, as the "?" overlay lists them: [keys, what, handler(ev) or null (listed only)].
const SHORTCUTS = [
  ["Ctrl+Z", "undo", null],
  ["Ctrl+Shift+Z, Ctrl+Y", "redo", null],
  ["Del, Backspace", "delete the selected point", null],
  ["F", "fit the view to the curve", () => fitView()],
  ["C", "curvature comb on / off", () => toggle("show-comb")],
  ["R", "radius plot on / off", () => toggle("show-radius")],
  ["P", "control polygon on / off", () => toggle("show-polygon")],
  ["G", "snap to grid on / off", () => { $("snap").checked = !$("snap").checked; }],
  ["M", "Modify toward the target", () => { if (!$("btn-modify").disabled) modify(); }],
  ["T", "Fair within tolerance", () => fairWithinTolerance()],
  ["Enter / Esc", "accept / revert a modification (Esc also closes this list)", null],
  ["?", "this list", () => showHelp(true)],
];
const KEYS = { f: 3, c: 4, r: 5, p: 6, g: 7, m: 8, t: 9, "?": 11 };

function showHelp(on) {
  $("help-overlay").hidden = !on;
  if (on) $("shortcut-table").replaceChildren(...SHORTCUTS.map(([k, what]) => h("tr", {}, h("td", {}, h("kbd", {}, k)), h("td", {}, what))));
}

// Fields that take typed text keep their keys (Ctrl+Z undoes the typing there); a checkbox, radio,
// select, range or button does not, so the shortcuts work after one of them was used.
const TEXT_INPUTS = new Set(["text", "number", "search", "email", "url", "tel", "password", "date", "time", "datetime-local", "month", "week"]);
export function takesText(el) {
  if (!el || !el.tagName) return false;
  if (el.isContentEditable || el.tagName === "TEXTAREA") return true;
  return el.tagName === "INPUT" && TEXT_INPUTS.has((el.getAttribute("type") || "text").toLowerCase());
}

function onKey(ev) {
  if (ev.key === "Escape" && !$("help-overlay").hidden) { showHelp(false); ev.preventDefault(); return; }
  if (takesText(ev.target)) return;
  const mod = ev.ctrlKey || ev.metaKey, key = ev.key.toLowerCase();
  if ((ev.key === "Delete" || ev.key === "Backspace") && state.selected !== null && !state.design.curve) { deletePoint(state.selected); ev.preventDefault(); }
  if (mod && key === "z") { step(ev.shiftKey ? redo : undo); ev.preventDefault(); return; }
  if (mod && key === "y") { step(redo); ev.preventDefault(); return; }
  if (mod || ev.altKey) return;
  // Enter accepts, also with the focus on the button that ran the fairing; on Revert or Cancel,
  // or in a select, it is that control's own
  const ownEnter = ev.target.tagName === "SELECT" || ev.target.id === "btn-revert" || ev.target.id === "btn-cancel";
  if (state.compare && ev.key === "Enter" && !ownEnter) { $("btn-accept").click(); ev.preventDefault(); return; }
  if (state.compare && ev.key === "Escape") { $("btn-revert").click(); ev.preventDefault(); return; }
  const k = KEYS[ev.key] ?? KEYS[key];
  if (k !== undefined) { SHORTCUTS[k][2](ev); ev.preventDefault(); }
}

// Drag and drop a file anywhere on the page: imported as "Import…" would.
function wireDrop() {
  let depth = 0;
  const hint = $("drop-hint");
  const files = (ev) => ev.dataTransfer && Array.from(ev.dataTransfer.types || []).includes("Files");
  window.addEventListener("dragenter", (ev) => { if (files(ev)) { depth++; hint.hidden = false; ev.preventDefault(); } });
  window.addEventListener("dragover", (ev) => { if (files(ev)) ev.preventDefault(); });
  window.addEventListener("dragleave", () => { depth = Math.max(0, depth - 1); if (!depth) hint.hidden = true; });
  window.addEventListener("drop", (ev) => {
    ev.preventDefault();
    depth = 0; hint.hidden = true;
    const f = ev.dataTransfer && ev.dataTransfer.files[0];
    if (f) importFileObject(f);
  });
}

wireEditing();
wireView();
watchGraphSize();
wireGraph(drawCurveCursor);
wireTargets();
wireFair();
wireFiles();
wireGlyph();
wireDrop();
wireTargetEdit();
$("btn-undo").addEventListener("click", () => step(undo));
$("btn-redo").addEventListener("click", () => step(redo));
$("btn-help").addEventListener("click", () => showHelp(true));
$("help-overlay").addEventListener("click", (ev) => { if (ev.target === $("help-overlay")) showHelp(false); });
window.addEventListener("keydown", onKey);
updateUndoButtons();
loadExample();
