// fairspline editor: the 3D view of a space curve (three.js WebGLRenderer, vendored under
// /static/vendor/three).  OrbitControls: drag to orbit, right-drag (or shift-drag) to pan, wheel
// to zoom.  Drawn: the curve, its curvature comb (teeth from R outward along -N, of length
// proportional to kappa, as the 2D comb points away from the centre of curvature), its torsion
// comb (teeth along the binormal B, of length proportional to the signed tau), the knots, the
// given points, the control polygon, and a grid under the curve for orientation.
//
// three.js is loaded on the first space curve (a dynamic import), so planar designs never pay
// for it; until it is loaded the editor is not idle (state.view3d.loading).
import { state } from "/static/state.js";
import { $ } from "/static/util.js";

const COLOURS = {
  background: 0xffffff, curve: 0x111827, comb: 0x0ea5e9, torsion: 0xa855f7, knot: 0xdc2626,
  point: 0x16a34a, polygon: 0x9ca3af, original: 0x9ca3af, grid: 0xd7dbe2, gridCentre: 0xb4bac6,
};
// teeth beyond COMB_CLIP x the reference (the 90th percentile |value|) are cut there (as in 2D)
const COMB_CLIP = 2.5;

let T = null;          // the three module, once loaded
let Controls = null;   // OrbitControls

// The 90th percentile of |values| (the finite ones): the reference tooth of a comb.
export function reference(values) {
  const a = Array.from(values, Math.abs).filter(Number.isFinite).sort((x, y) => x - y);
  if (!a.length) return 0;
  return a[Math.floor(0.9 * (a.length - 1))] || a[a.length - 1];
}

async function load() {
  if (T) return;
  const [three, orbit] = await Promise.all([import("three"), import("/static/vendor/three/OrbitControls.js")]);
  T = three; Controls = orbit.OrbitControls;
}

function create() {
  const box = $("view3d");
  const renderer = new T.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(COLOURS.background, 1);
  renderer.domElement.id = "view3d-canvas";
  box.appendChild(renderer.domElement);
  const camera = new T.PerspectiveCamera(35, 1, 1e-3, 1e4);
  camera.up.set(0, 0, 1);  // z up, as CAD programs show space curves; set before the controls read it
  const controls = new Controls(camera, renderer.domElement);
  controls.enableDamping = false;
  controls.screenSpacePanning = true;
  const scene = new T.Scene();
  const content = new T.Group();
  scene.add(content);
  const v = { renderer, camera, controls, scene, content, loading: false, fitted: false, frames: 0, combs: {} };
  controls.addEventListener("change", () => render(v));
  new ResizeObserver(() => { resize(v); render(v); }).observe(box);
  resize(v);
  return v;
}

function resize(v) {
  const r = $("view3d").getBoundingClientRect();
  if (!(r.width > 0 && r.height > 0)) return;
  v.renderer.setSize(r.width, r.height, false);
  v.camera.aspect = r.width / r.height;
  v.camera.updateProjectionMatrix();
}

function render(v) {
  v.renderer.render(v.scene, v.camera);
  v.frames++;
}

// Draw the current space curve (loading three.js first when needed).
export function draw3d() {
  if (!state.view3d) state.view3d = { loading: true };
  const v = state.view3d;
  if (v.loading) {
    if (!v.promise) {
      v.promise = load().then(() => {
        state.view3d = create();
        draw3d();
      }).catch((e) => {
        state.view3d = { loading: false, error: String(e) };
        $("curve-legend").textContent = `the 3D view could not start: ${e}`;
      });
    }
    return;
  }
  if (v.error) return;
  clear(v.content);
  const s = state.current && state.current.samples;
  if (!s || s.dim !== 3) { render(v); return; }
  build(v, s);
  if (!v.fitted) { fit3d(); v.fitted = true; }
  render(v);
}

function clear(group) {
  for (const o of group.children.slice()) {
    group.remove(o);
    o.traverse((x) => { if (x.geometry) x.geometry.dispose(); if (x.material) x.material.dispose(); });
  }
}

const shown = (id) => $(id).checked;

function line(points, colour, opts = {}) {
  const g = new T.BufferGeometry().setAttribute("position", new T.Float32BufferAttribute(points, 3));
  const m = opts.dashed ? new T.LineDashedMaterial({ color: colour, dashSize: opts.dash, gapSize: opts.dash })
    : new T.LineBasicMaterial({ color: colour, transparent: !!opts.opacity, opacity: opts.opacity ?? 1 });
  const obj = opts.segments ? new T.LineSegments(g, m) : new T.Line(g, m);
  if (opts.dashed) obj.computeLineDistances();
  return obj;
}

// The size of the curve: the diagonal of its stations' bounding box, and the box.
function bounds(s) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < s.m; i++) {
    const p = [s.x[i], s.y[i], s.z[i]];
    for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
  }
  return { lo, hi, size: Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]), 1e-9) };
}

// Teeth from each station along `dir` (unit vectors) times value x scale, clipped at clip; the
// teeth and their envelope as flat position arrays.
function comb(s, values, dir, scale, clip) {
  const teeth = [], env = [];
  let clipped = 0;
  for (let i = 0; i < s.m; i++) {
    let v = values[i];
    const d = [dir[0][i], dir[1][i], dir[2][i]];
    if (!Number.isFinite(v) || !d.every(Number.isFinite)) continue;
    if (Math.abs(v) > clip) { v = Math.sign(v) * clip; clipped++; }
    const e = [s.x[i] + d[0] * v * scale, s.y[i] + d[1] * v * scale, s.z[i] + d[2] * v * scale];
    teeth.push(s.x[i], s.y[i], s.z[i], ...e);
    env.push(...e);
  }
  return { teeth, env, clipped };
}

function addComb(v, name, s, values, dir, colour, size) {
  const ref = reference(values);
  const factor = Math.pow(10, +$("comb-scale").value);
  const scale = ref > 0 ? (0.08 * size) / ref * factor : 0;
  const clip = ref > 0 ? COMB_CLIP * ref * Math.pow(10, -Math.min(0, +$("comb-scale").value)) : Infinity;
  const c = comb(s, values, dir, scale, clip);
  v.combs[name] = { reference: ref, scale, clipped: c.clipped, teeth: c.teeth.length / 6 };
  if (!c.teeth.length) return;
  v.content.add(line(c.teeth, colour, { segments: true, opacity: 0.55 }));
  v.content.add(line(c.env, colour));
}

function sphere(p, r, colour) {
  const m = new T.Mesh(new T.SphereGeometry(r, 12, 8), new T.MeshBasicMaterial({ color: colour }));
  m.position.set(p[0], p[1], p[2]);
  return m;
}

function build(v, s) {
  const { lo, hi, size } = bounds(s);
  v.bounds = { lo, hi, size };
  // a grid on the plane below the curve, for a sense of up and of depth
  const span = Math.max(hi[0] - lo[0], hi[1] - lo[1], 1e-9) * 1.4;
  const step = Math.pow(10, Math.floor(Math.log10(span / 4)));
  const cells = Math.max(2, Math.ceil(span / step));
  const grid = new T.GridHelper(cells * step, cells, COLOURS.gridCentre, COLOURS.grid);
  grid.rotation.x = Math.PI / 2;  // GridHelper lies in the xz-plane; z is up here
  grid.position.set((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2] - 0.05 * size);
  v.content.add(grid);
  const axes = new T.AxesHelper(0.15 * size);
  axes.position.set(lo[0], lo[1], lo[2] - 0.05 * size);
  v.content.add(axes);

  const pts = [];
  for (let i = 0; i < s.m; i++) pts.push(s.x[i], s.y[i], s.z[i]);
  if (state.compare && state.compare.original.samples.dim === 3) {
    const o = state.compare.original.samples, op = [];
    for (let i = 0; i < o.m; i++) op.push(o.x[i], o.y[i], o.z[i]);
    v.content.add(line(op, COLOURS.original, { dashed: true, dash: 0.01 * size }));
  }
  // the curve as a tube, so it reads as the thick line of the 2D view (WebGL lines are 1 px)
  const path = new T.CatmullRomCurve3(Array.from({ length: s.m }, (_, i) => new T.Vector3(s.x[i], s.y[i], s.z[i])));
  const tube = new T.Mesh(new T.TubeGeometry(path, Math.min(2000, 2 * s.m), 0.0035 * size, 6, false),
    new T.MeshBasicMaterial({ color: COLOURS.curve }));
  tube.name = "curve";
  v.content.add(tube);

  v.combs = {};
  if (shown("show-comb")) addComb(v, "curvature", s, s.kappa, [neg(s.nx), neg(s.ny), neg(s.nz)], COLOURS.comb, size);
  if (shown("show-torsion")) addComb(v, "torsion", s, s.tau, [s.bx, s.by, s.bz], COLOURS.torsion, size);
  if (shown("show-knots")) for (const k of s.knots) v.content.add(sphere([k.x, k.y, k.z], 0.008 * size, COLOURS.knot));
  const { design } = state;
  if (!design.curve && !state.compare) {
    for (const p of design.points) if (p.length === 3) v.content.add(sphere(p, 0.011 * size, COLOURS.point));
  }
  if (shown("show-polygon")) {
    const cp = state.current.doc.control_points.flat();
    v.content.add(line(cp, COLOURS.polygon, { dashed: true, dash: 0.012 * size }));
  }
}

const neg = (a) => Float64Array.from(a, (x) => -x);

// Look at the whole curve from the front-right, above (the default view direction).
export function fit3d() {
  const v = state.view3d;
  if (!v || !v.camera || !v.bounds) return;
  const { lo, hi, size } = v.bounds;
  const centre = new T.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
  const dir = new T.Vector3(1.0, -1.6, 0.9).normalize();
  const fov = (v.camera.fov * Math.PI) / 180;
  const dist = (0.62 * size) / Math.tan(fov / 2) / Math.min(1, v.camera.aspect);
  v.camera.position.copy(centre).addScaledVector(dir, dist);
  v.camera.near = dist / 100; v.camera.far = dist * 100;
  v.camera.updateProjectionMatrix();
  v.controls.target.copy(centre);
  v.controls.update();
  render(v);
}
