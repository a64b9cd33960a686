// fairspline editor: undo and redo of the design (snapshots of state.design).
import { state } from "/static/state.js";
import { $, clone } from "/static/util.js";

const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);

// Undo (redo) is offered while a snapshot differs from the design shown: one equal to it is
// passed over by the step (below), so a button that would change nothing is disabled.
export function updateUndoButtons() {
  const now = JSON.stringify(state.design);
  const can = (list) => { for (let i = list.length - 1; i >= 0; i--) if (JSON.stringify(list[i]) !== now) return true; return false; };
  $("btn-undo").disabled = !can(state.history.undo);
  $("btn-redo").disabled = !can(state.history.redo);
}

// Remember the design before an edit.  A snapshot equal to the last one is not kept again (the
// edit between them changed nothing): every undo step changes the design.
let pushed = false;  // the last pushHistory kept a snapshot (dropHistory takes only that one back)
export function pushHistory() {
  const { history } = state;
  const top = history.undo[history.undo.length - 1];
  pushed = !(top && same(top, state.design));
  if (!pushed) { history.redo.length = 0; updateUndoButtons(); return; }
  history.undo.push(clone(state.design));
  if (history.undo.length > 200) history.undo.shift();
  history.redo.length = 0;
  updateUndoButtons();
}

// Forget the last snapshot (an edit that turned out to change nothing, e.g. a click without a drag).
export function dropHistory() {
  if (pushed) state.history.undo.pop();
  pushed = false;
  updateUndoButtons();
}

// Snapshots equal to the design shown (an edit that turned out to change nothing, e.g. "Example"
// on the example) are passed over: an undo or redo that would change nothing is not a step.
function step(from, to) {
  while (from.length && same(from[from.length - 1], state.design)) from.pop();
  if (!from.length) { updateUndoButtons(); return false; }
  to.push(clone(state.design));
  Object.assign(state.design, clone(from.pop()));
  updateUndoButtons();
  return true;
}

// Step the design back (undo) or forward (redo); true when it changed (the caller redraws).
export const undo = () => step(state.history.undo, state.history.redo);
export const redo = () => step(state.history.redo, state.history.undo);
