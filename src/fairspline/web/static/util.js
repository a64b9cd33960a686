// fairspline editor: small DOM and number-formatting helpers shared by the modules.

export const $ = (id) => document.getElementById(id);
const SVGNS = "http://www.w3.org/2000/svg";

// An SVG element with attributes, appended to `parent` when given.
export function svgEl(tag, attrs, parent) {
  const e = document.createElementNS(SVGNS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}

// An HTML element whose children are nodes or strings (strings become text, never markup:
// messages from the server may echo what the user typed).
export function h(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const k in attrs || {}) {
    e.setAttribute(k, attrs[k]);
  }
  e.append(...children.map((c) => (c instanceof Node ? c : String(c))));
  return e;
}

// A legend swatch: <i> with a colour and an optional class ("dashed", "dot").
export function swatch(style, cls) {
  const i = document.createElement("i");
  if (cls) i.className = cls;
  if (style) i.setAttribute("style", style);
  return i;
}

export function setStatus(text, isError = false) {
  const el = $("status");
  el.textContent = text;
  el.classList.toggle("error", isError);
  el.title = text;
}

export const fmt = (v, d = 4) => (v === null || v === undefined || Number.isNaN(v) ? "–" :
  Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(2) : (+v).toFixed(d));
// axis labels: three significant digits of the axis span, short enough for the margin
export const tick = (v, step) => {
  if (Math.abs(v) < 1e-9 * step) return "0";
  const a = Math.abs(v);
  if (a >= 1e6 || a < 1e-4) return v.toExponential(1);
  return v.toFixed(Math.max(0, -Math.floor(Math.log10(step) + 1e-9)));
};
export const niceStep = (span, n) => {
  const raw = span / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
  return [1, 2, 5, 10].map((f) => f * mag).find((v) => v >= raw);
};
export const pct = (v) => (v === null || v === undefined ? "–" : `${(100 * v).toFixed(2)} %`);
export const clone = (o) => JSON.parse(JSON.stringify(o));

// The number in field `id`, checked: null when empty and optional, undefined (with a message
// next to the field naming it as the page does, and the field marked) when not acceptable.
export function readNumber(id, label, { integer = false, min = null, max = null, positive = false, optional = false } = {}) {
  const el = $(id);
  const raw = el.value.trim();
  let msg = null, v = null;
  if (raw === "") {
    if (!optional) msg = `${label} must be given`;
  } else {
    v = Number(raw);
    if (!Number.isFinite(v)) msg = `${label} must be a number; got “${raw}”`;
    else if (positive && !(v > 0)) msg = `${label} must be greater than 0; got ${raw}`;
    else if (integer && !Number.isInteger(v)) msg = `${label} must be a whole number; got ${raw}`;
    else if (min !== null && v < min) msg = `${label} must be at least ${min}; got ${raw}`;
    else if (max !== null && v > max) msg = `${label} must be at most ${max}; got ${raw}`;
  }
  fieldMessage(el, msg);
  return msg ? undefined : v;
}

// Mark field `el` as bad with `msg` beside it (and in the status bar), or clear the mark.
export function fieldMessage(el, msg) {
  el.classList.toggle("field-error", !!msg);
  let note = el.parentElement.querySelector(".field-message");
  if (!msg) { if (note) note.remove(); return; }
  if (!note) { note = h("div", { class: "field-message", role: "alert" }); el.parentElement.appendChild(note); }
  note.textContent = msg;
  setStatus(msg, true);
}
