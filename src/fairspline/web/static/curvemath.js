// fairspline editor: the small math module behind the display (no dependencies).
//
// Evaluates a B-spline of any degree on any knot vector (de Boor basis derivatives, The NURBS
// Book A2.3), and samples it at stations equally spaced in arc length with everything the
// curvature comb, radius plot, derivative display and distribution graph need.  The samples
// come from each knot span's polynomial in power form (its Taylor coefficients at the span's
// start, from A2.3 once per span), evaluated by Horner's rule: several times cheaper than
// de Boor at every one of the ~30 evaluations per station, which is what a drag redraws.
// This module solves nothing (interp.js solves the design's curve while a point is dragged).
//
// Conventions (SPEC.md §3): kappa = (x'y'' - y'x'') / |R'|^3, counter-clockwise positive;
// the normal n is the unit tangent turned counter-clockwise, so the centre of curvature is at
// R + n / kappa.  Radii are capped at `radiusLimit` (|rho| <= limit, sign of kappa).

// Gauss-Legendre, 4 points on [-1, 1]: exact for polynomials of degree 7 on each sub-interval.
const GL_X = [-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526];
const GL_W = [0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538];

export function makeCurve(doc) {
  // doc: a fairspline.curve document.  Returns a plain object the functions below take.
  const p = doc.degree;
  const knots = Float64Array.from(doc.knots);
  // dim 3: a space curve; evaluate() then gives [x, y, z] (sample() is planar only: the server
  // samples space curves, with their torsion, fairspline.space_profile)
  const n = doc.control_points.length, dim = n && doc.control_points[0].length === 3 ? 3 : 2;
  const cx = new Float64Array(n), cy = new Float64Array(n), cz = new Float64Array(n);
  doc.control_points.forEach((q, i) => { cx[i] = q[0]; cy[i] = q[1]; cz[i] = dim === 3 ? q[2] : 0; });
  const a = knots[p], b = knots[n];
  const breaks = [];
  for (let i = p; i <= n; i++) {
    if (breaks.length === 0 || knots[i] > breaks[breaks.length - 1]) breaks.push(knots[i]);
  }
  return { p, knots, n, dim, cx, cy, cz, a, b, breaks, doc };
}

function findSpan(c, t) {
  // k with knots[k] <= t < knots[k+1], p <= k <= n - 1 (the last span includes b).
  const { knots, p, n } = c;
  if (t >= knots[n]) {
    let k = n - 1;
    while (k > p && knots[k] >= knots[n]) k--;
    return k;
  }
  if (t <= knots[p]) {
    let k = p;
    while (k < n - 1 && knots[k + 1] <= t) k++;
    return k;
  }
  let lo = p, hi = n;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t < knots[mid]) hi = mid; else lo = mid;
  }
  return lo;
}

// Scratch arrays sized for degree <= 15.
const _left = new Float64Array(16), _right = new Float64Array(16);
const _ndu = Array.from({ length: 16 }, () => new Float64Array(16));
const _a = [new Float64Array(16), new Float64Array(16)];
const _ders = Array.from({ length: 16 }, () => new Float64Array(16));

function basisDerivs(c, k, t, nd) {
  // The NURBS Book A2.3: derivatives 0..nd of the p + 1 non-zero basis functions at t.
  const { knots, p } = c;
  const ndu = _ndu, left = _left, right = _right, ders = _ders;
  ndu[0][0] = 1.0;
  for (let j = 1; j <= p; j++) {
    left[j] = t - knots[k + 1 - j];
    right[j] = knots[k + j] - t;
    let saved = 0.0;
    for (let r = 0; r < j; r++) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const tmp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * tmp;
      saved = left[j - r] * tmp;
    }
    ndu[j][j] = saved;
  }
  for (let j = 0; j <= p; j++) ders[0][j] = ndu[j][p];
  for (let r = 0; r <= p; r++) {
    let s1 = 0, s2 = 1;
    const a = _a;
    a[0][0] = 1.0;
    for (let kk = 1; kk <= nd; kk++) {
      let d = 0.0;
      const rk = r - kk, pk = p - kk;
      if (r >= kk) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const j1 = rk >= -1 ? 1 : -rk;
      const j2 = r - 1 <= pk ? kk - 1 : p - r;
      for (let j = j1; j <= j2; j++) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][kk] = -a[s1][kk - 1] / ndu[pk + 1][r];
        d += a[s2][kk] * ndu[r][pk];
      }
      ders[kk][r] = d;
      const tmp = s1; s1 = s2; s2 = tmp;
    }
  }
  let f = p;
  for (let kk = 1; kk <= nd; kk++) {
    for (let j = 0; j <= p; j++) ders[kk][j] *= f;
    f *= p - kk;
  }
  return ders;
}

export function evaluate(c, t, nd = 2) {
  // [[x, y], [x', y'], ...] up to derivative order nd (<= 2) at parameter t ([x, y, z], ... in 3D).
  const tt = Math.min(Math.max(t, c.a), c.b);
  const k = findSpan(c, tt);
  const ders = basisDerivs(c, k, tt, Math.min(nd, c.p));
  const out = [];
  for (let d = 0; d <= nd; d++) {
    let x = 0, y = 0, z = 0;
    if (d <= c.p) {
      for (let j = 0; j <= c.p; j++) {
        const w = ders[d][j];
        x += w * c.cx[k - c.p + j];
        y += w * c.cy[k - c.p + j];
        z += w * c.cz[k - c.p + j];
      }
    }
    out.push(c.dim === 3 ? [x, y, z] : [x, y]);
  }
  return out;
}

// ------------------------------------------------------------------ power form of the spans
// Span i of c.breaks, [b_i, b_{i+1}], as x(t) = sum_j a_j u^j, u = (t - b_i) / h_i, h_i its
// length: a_j = x^{(j)}(b_i) h_i^j / j!, from the right at b_i (the span de Boor uses there).
function powerForm(c) {
  if (c.power) return c.power;
  const { p } = c, ns = c.breaks.length - 1, w = p + 1;
  const ax = new Float64Array(ns * w), ay = new Float64Array(ns * w), h = new Float64Array(ns);
  for (let i = 0; i < ns; i++) {
    const t0 = c.breaks[i];
    h[i] = c.breaks[i + 1] - t0;
    const k = findSpan(c, t0);
    const ders = basisDerivs(c, k, t0, p);
    let f = 1;  // h^j / j!
    for (let j = 0; j <= p; j++) {
      let x = 0, y = 0;
      for (let q = 0; q <= p; q++) { x += ders[j][q] * c.cx[k - p + q]; y += ders[j][q] * c.cy[k - p + q]; }
      ax[i * w + j] = x * f; ay[i * w + j] = y * f;
      f *= h[i] / (j + 1);
    }
  }
  c.power = { ax, ay, h, w, ns };
  return c.power;
}

function spanIndex(c, t) {
  // i with breaks[i] <= t < breaks[i+1] (the last span includes its end), as findSpan
  const br = c.breaks;
  let lo = 0, hi = br.length - 1;
  if (t >= br[hi - 1]) return hi - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t < br[mid]) hi = mid; else lo = mid;
  }
  return lo;
}

// Position and first two derivatives of span i at t, into out[0..5] = x, y, x', y', x'', y''.
function evalSpan(c, i, t, out) {
  const { ax, ay, h, w } = powerForm(c);
  const o = i * w, hi = h[i], u = (t - c.breaks[i]) / hi;
  let x = ax[o + w - 1], y = ay[o + w - 1], dx = 0, dy = 0, ddx = 0, ddy = 0;
  for (let j = w - 2; j >= 0; j--) {
    ddx = ddx * u + 2 * dx; ddy = ddy * u + 2 * dy;
    dx = dx * u + x; dy = dy * u + y;
    x = x * u + ax[o + j]; y = y * u + ay[o + j];
  }
  out[0] = x; out[1] = y;
  out[2] = dx / hi; out[3] = dy / hi;
  out[4] = ddx / (hi * hi); out[5] = ddy / (hi * hi);
  return out;
}

function speedSpan(c, i, t) {
  // |R'(t)| on span i (Horner on the derivative only)
  const { ax, ay, h, w } = powerForm(c);
  const o = i * w, u = (t - c.breaks[i]) / h[i];
  let dx = (w - 1) * ax[o + w - 1], dy = (w - 1) * ay[o + w - 1];
  for (let j = w - 2; j >= 1; j--) { dx = dx * u + j * ax[o + j]; dy = dy * u + j * ay[o + j]; }
  return Math.hypot(dx, dy) / h[i];
}

export function arcTable(c, perSpan = 8) {
  // Cumulative arc length at perSpan sub-intervals of each knot span (4-point Gauss-Legendre).
  const ts = [c.a], ss = [0];
  let s = 0;
  for (let i = 0; i + 1 < c.breaks.length; i++) {
    const t0 = c.breaks[i], t1 = c.breaks[i + 1], h = (t1 - t0) / perSpan;
    for (let j = 0; j < perSpan; j++) {
      const u0 = t0 + j * h, half = h / 2, mid = u0 + half;
      let acc = 0;
      for (let g = 0; g < 4; g++) acc += GL_W[g] * speedSpan(c, i, mid + half * GL_X[g]);
      s += acc * half;
      ts.push(u0 + h);
      ss.push(s);
    }
  }
  return { t: Float64Array.from(ts), s: Float64Array.from(ss), total: s };
}

function tAtS(c, table, target) {
  // Invert s(t): bracket in the table, then Newton steps on the sub-interval (ds/dt = speed).
  const { t, s } = table;
  let lo = 0, hi = s.length - 1;
  if (target <= 0) return c.a;
  if (target >= table.total) return c.b;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (s[mid] <= target) lo = mid; else hi = mid;
  }
  const t0 = t[lo], t1 = t[hi], s0 = s[lo], s1 = s[hi];
  const span = spanIndex(c, t0);  // the table's sub-interval [t0, t1] lies in one span
  let u = s1 > s0 ? t0 + (t1 - t0) * (target - s0) / (s1 - s0) : t0;
  // Newton on s(u) = target; s(u) - s0 by 4-point Gauss-Legendre on [t0, u].  Stop once the
  // arc-length residual is below 1e-12 of the perimeter (usually after 1-2 steps).
  for (let it = 0; it < 4; it++) {
    const half = (u - t0) / 2, mid = t0 + half;
    let acc = 0;
    for (let g = 0; g < 4; g++) acc += GL_W[g] * speedSpan(c, span, mid + half * GL_X[g]);
    const f = s0 + acc * half - target;
    if (Math.abs(f) <= 1e-12 * table.total) break;
    const v = speedSpan(c, span, u);
    if (!(v > 0)) break;
    u = Math.min(Math.max(u - f / v, t0), t1);
  }
  return u;
}

export function defaultRadiusLimit(c) {
  // SPEC.md: 10 x the curve's size (bounding-box diagonal of the control points).
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 0; i < c.n; i++) {
    x0 = Math.min(x0, c.cx[i]); x1 = Math.max(x1, c.cx[i]);
    y0 = Math.min(y0, c.cy[i]); y1 = Math.max(y1, c.cy[i]);
  }
  return 10 * Math.max(Math.hypot(x1 - x0, y1 - y0), 1e-300);
}

export function sample(c, m, radiusLimit) {
  // m stations equally spaced in arc length, ends included.
  const table = arcTable(c);
  const L = table.total;
  const limit = radiusLimit || defaultRadiusLimit(c);
  const out = {
    m, perimeter: L, radiusLimit: limit,
    t: new Float64Array(m), s: new Float64Array(m),
    x: new Float64Array(m), y: new Float64Array(m),
    nx: new Float64Array(m), ny: new Float64Array(m),
    kappa: new Float64Array(m), radius: new Float64Array(m), speed: new Float64Array(m),
  };
  const e = new Float64Array(6);
  for (let i = 0; i < m; i++) {
    const si = m > 1 ? (L * i) / (m - 1) : 0;
    const ti = tAtS(c, table, si);
    evalSpan(c, spanIndex(c, ti), ti, e);
    const v2 = e[2] * e[2] + e[3] * e[3], v = Math.sqrt(v2);
    const k = (e[2] * e[5] - e[3] * e[4]) / (v2 * v);
    out.t[i] = ti; out.s[i] = si; out.x[i] = e[0]; out.y[i] = e[1];
    out.nx[i] = v > 0 ? -e[3] / v : 0; out.ny[i] = v > 0 ? e[2] / v : 0;
    out.kappa[i] = Number.isFinite(k) ? k : 0;
    out.speed[i] = v;
    const ak = Math.abs(out.kappa[i]);
    out.radius[i] = ak * limit > 1 ? 1 / out.kappa[i] : (out.kappa[i] < 0 ? -limit : limit);
  }
  // geometric knot positions and their arc lengths
  out.knots = c.breaks.map((tb) => {
    const [r] = evaluate(c, tb, 0);
    return { t: tb, x: r[0], y: r[1], s: sOfT(table, c, tb) };
  });
  return out;
}

function sOfT(table, c, tq) {
  const { t, s } = table;
  let lo = 0, hi = t.length - 1;
  if (tq <= t[0]) return 0;
  if (tq >= t[hi]) return table.total;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= tq) lo = mid; else hi = mid;
  }
  const half = (tq - t[lo]) / 2, mid = t[lo] + half;
  let acc = 0;
  const span = spanIndex(c, t[lo]);
  for (let g = 0; g < 4; g++) acc += GL_W[g] * speedSpan(c, span, mid + half * GL_X[g]);
  return s[lo] + acc * half;
}

export function nearestParam(c, px, py, samplesPerSpan = 16) {
  // Parameter of the curve point nearest to (px, py) (dense search, then a few Newton steps).
  let best = c.a, bd = Infinity;
  for (let i = 0; i + 1 < c.breaks.length; i++) {
    const t0 = c.breaks[i], t1 = c.breaks[i + 1];
    for (let j = 0; j <= samplesPerSpan; j++) {
      const t = t0 + ((t1 - t0) * j) / samplesPerSpan;
      const [r] = evaluate(c, t, 0);
      const d = (r[0] - px) ** 2 + (r[1] - py) ** 2;
      if (d < bd) { bd = d; best = t; }
    }
  }
  let t = best;
  for (let it = 0; it < 4; it++) {
    const [r, d1, d2] = evaluate(c, t, 2);
    const ex = r[0] - px, ey = r[1] - py;
    const f = ex * d1[0] + ey * d1[1];
    const fp = d1[0] * d1[0] + d1[1] * d1[1] + ex * d2[0] + ey * d2[1];
    if (!(fp > 0)) break;
    t = Math.min(Math.max(t - f / fp, c.a), c.b);
  }
  const [r] = evaluate(c, t, 0);
  return { t, x: r[0], y: r[1], dist: Math.hypot(r[0] - px, r[1] - py) };
}
