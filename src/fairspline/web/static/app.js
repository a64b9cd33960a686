// fairspline editor: the page's entry module.  The server solves (interpolate, fit, target,
// fair, export); curvemath.js samples the returned curve for the display, so the comb and
// graphs redraw without a second round trip.
//
// The editor's state is the one object of state.js; each module below draws or edits one part
// of the page and wires its own controls here.
import { deletePoint, wireEditing } from "/static/editing.js";
import { wireFair } from "/static/fair.js";
import { loadExample, wireFiles } from "/static/files.js";
import { regenerate } from "/static/generation.js";
import { watchGraphSize } from "/static/graph.js";
import { redo, undo, updateUndoButtons } from "/static/history.js";
import { syncControls, wireTargets } from "/static/panels.js";
import { state } from "/static/state.js";
import { $ } from "/static/util.js";
import { wireView } from "/static/view.js";

// Undo and redo restore a design snapshot: the controls show it and the curve is solved again.
function step(move) {
  if (move()) { syncControls(); regenerate(); }
}

function onKey(ev) {
  if (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT") return;
  const mod = ev.ctrlKey || ev.metaKey, key = ev.key.toLowerCase();
  if ((ev.key === "Delete" || ev.key === "Backspace") && state.selected !== null) { deletePoint(state.selected); ev.preventDefault(); }
  if (mod && key === "z") { step(ev.shiftKey ? redo : undo); ev.preventDefault(); }
  if (mod && key === "y") { step(redo); ev.preventDefault(); }
}

wireEditing();
wireView();
watchGraphSize();
wireTargets();
wireFair();
wireFiles();
$("btn-undo").addEventListener("click", () => step(undo));
$("btn-redo").addEventListener("click", () => step(redo));
window.addEventListener("keydown", onKey);
updateUndoButtons();
loadExample();
