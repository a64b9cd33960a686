// fairspline editor: undo and redo of the design (snapshots of state.design).
import { state } from "/static/state.js";
import { $, clone } from "/static/util.js";

export function updateUndoButtons() {
  $("btn-undo").disabled = !state.history.undo.length;
  $("btn-redo").disabled = !state.history.redo.length;
}

// Remember the design before an edit.
export function pushHistory() {
  const { history } = state;
  history.undo.push(clone(state.design));
  if (history.undo.length > 200) history.undo.shift();
  history.redo.length = 0;
  updateUndoButtons();
}

// Forget the last snapshot (an edit that turned out to change nothing, e.g. a click without a drag).
export function dropHistory() {
  state.history.undo.pop();
  updateUndoButtons();
}

function step(from, to) {
  if (!from.length) return false;
  to.push(clone(state.design));
  Object.assign(state.design, clone(from.pop()));
  updateUndoButtons();
  return true;
}

// Step the design back (undo) or forward (redo); true when it changed (the caller redraws).
export const undo = () => step(state.history.undo, state.history.redo);
export const redo = () => step(state.history.redo, state.history.undo);
