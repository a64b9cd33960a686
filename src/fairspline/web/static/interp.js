// fairspline editor: the design's curve solved in the page, while a point is dragged.
//
// The same quintic B-spline systems the server solves (fairspline.interpolate and
// fairspline.fit, SPEC.md §4, paper §3), built row by row and solved in O(m) on the band:
//
// * natural ends (paper §3.1): Eq. (11) at every point, R'' = R'''' = 0 at both ends
//   (Eqs. 12-14); a square system of small bandwidth, banded LU with partial pivoting;
// * four gradients (Eq. 15) in place of the end conditions: the same, with the gradient rows
//   next to their point's position row;
// * closed: the periodic curve through the points (periodic knots, m unknowns, the control
//   points repeating after the first m).  The cyclic band is made an ordinary band by
//   interleaving the unknowns (0, m-1, 1, m-2, ...).  With gradients a closed design is
//   overdetermined (m + 4 rows, m unknowns) and the library keeps the positions exactly
//   (equality-constrained least squares): the m position rows alone fix the curve, so it is
//   the periodic interpolant, which is solved here;
// * fit (paper §3.2, m > 4): Eq. (11) and Eq. (15) at every point, least squares with unit
//   weights, by Givens rotations into the band of R (no normal equations).
//
// Knots (fairspline._natural.knot_layout): uniform, the paper's floating t = i knots
// -5 ... m+4; chord and centripetal, clamped knots at the points' parameters (scipy's layout);
// closed, the parameters continued periodically.
//
// Where the page cannot reproduce the server's system, solveDesign returns null with the
// reason in `why`, and the editor waits for the server: space designs (their stations come
// from the server anyway), fit with m <= 4 (exact minimum-energy solutions, KKT on the
// server), input the library rejects (consecutive repeats, non-finite numbers, bad indices),
// and a numerically singular system (the server's rank classification and its message).
// No dependencies: this module also runs outside the page.

const P = 5;  // the paper's quintic

// t_0 ... t_{m-1} (and t_m, the closing point, when closed): fairspline.parameters.
export function parameters(points, parametrization, closed) {
  const m = points.length, n = m + (closed ? 1 : 0);
  const t = new Float64Array(n);
  if (parametrization === "uniform") { for (let i = 0; i < n; i++) t[i] = i; return t; }
  for (let i = 1; i < n; i++) {
    const a = points[i - 1], b = points[i % m];
    let s = 0;
    for (let j = 0; j < a.length; j++) s += (b[j] - a[j]) ** 2;
    const h = Math.sqrt(s);
    t[i] = t[i - 1] + (parametrization === "centripetal" ? Math.sqrt(h) : h);
  }
  return t;
}

// {knots, nBasis, unknowns}: fairspline._natural.knot_layout (closed: basis j is unknown j % m).
export function knotLayout(t, parametrization, closed) {
  if (closed) {
    const m = t.length - 1, period = t[m] - t[0], knots = new Float64Array(m + 2 * P + 1);
    for (let k = -P; k <= m + P; k++) {
      const q = Math.floor(k / m), r = k - q * m;
      knots[k + P] = t[r] + q * period;
    }
    return { knots, nBasis: m + P, unknowns: m };
  }
  const m = t.length, knots = new Float64Array(m + 2 * P);
  if (parametrization === "uniform") {
    for (let i = 0; i < knots.length; i++) knots[i] = i - P;
  } else {
    for (let i = 0; i < P; i++) { knots[i] = t[0]; knots[m + P + i] = t[m - 1]; }
    knots.set(t, P);
  }
  return { knots, nBasis: m + 4, unknowns: m + 4 };
}

function findSpan(knots, nBasis, x) {
  // k with knots[k] <= x < knots[k+1], P <= k <= nBasis - 1 (the last span includes its end)
  let lo = P, hi = nBasis;
  if (x >= knots[nBasis]) {
    let k = nBasis - 1;
    while (k > P && knots[k] >= knots[nBasis]) k--;
    return k;
  }
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (x < knots[mid]) hi = mid; else lo = mid;
  }
  return lo;
}

// The derivative of order `order` of the P + 1 basis functions non-zero on span k at x:
// N_{k-P+j}^{(order)}(x) for j = 0..P.  The degree P - order basis by Cox-de Boor (The NURBS
// Book A2.2), then the derivative formula (Eq. 2.9) once per degree:
// D N_{i,d} = d (D' N_{i,d-1} / (u_{i+d} - u_i) - D' N_{i+1,d-1} / (u_{i+d+1} - u_{i+1})).
function basisDerivative(knots, k, x, order) {
  const q = P - order;  // degree of the basis the derivative starts from
  const N = new Float64Array(P + 1);
  // lower-degree basis N_{k-q..k}^{q}(x), Cox-de Boor, stored at N[order + j]
  const b = new Float64Array(q + 1);
  b[0] = 1;
  for (let d = 1; d <= q; d++) {
    let saved = 0;
    for (let r = 0; r < d; r++) {
      const left = knots[k - d + 1 + r], right = knots[k + 1 + r];
      const tmp = right > left ? b[r] / (right - left) : 0;
      b[r] = saved + (right - x) * tmp;
      saved = (x - left) * tmp;
    }
    b[d] = saved;
  }
  for (let j = 0; j <= q; j++) N[order + j] = b[j];
  for (let d = q + 1; d <= P; d++) {
    // N[j], j = P-d+1 .. P, holds the degree-(d-1) functions N_{k-P+j}: raise them to degree d
    for (let j = P - d; j <= P; j++) {
      const i = k - P + j;
      const cur = j > P - d ? N[j] : 0, nxt = j < P ? N[j + 1] : 0;
      const l1 = knots[i + d] - knots[i], l2 = knots[i + d + 1] - knots[i + 1];
      N[j] = d * ((l1 > 0 ? cur / l1 : 0) - (l2 > 0 ? nxt / l2 : 0));
    }
  }
  return N;
}

// A row {x, order}: {first, coef}, the basis index of its first coefficient and the P + 1
// coefficients of the order-th derivative at x.
function rowCoefficients(knots, nBasis, row) {
  const k = findSpan(knots, nBasis, row.x);
  return { first: k - P, coef: basisDerivative(knots, k, row.x, row.order) };
}

// Banded LU with partial pivoting (LAPACK gbtrf/gbtrs on a row-window layout): A given as
// rows {first, coef[]} (absolute columns), right-hand side B (n x d).  Returns X or null
// when a pivot is below 1e-13 of the largest entry (numerically singular).
export function bandSolve(n, rows, B, d) {
  let kl = 0, ku = 0, big = 0;
  for (let r = 0; r < n; r++) {
    const { first, coef } = rows[r];
    let lo = Infinity, hi = -Infinity;
    for (let j = 0; j < coef.length; j++) {
      if (coef[j] !== 0) { lo = Math.min(lo, first + j); hi = Math.max(hi, first + j); big = Math.max(big, Math.abs(coef[j])); }
    }
    if (lo === Infinity) return null;  // an empty row: singular
    kl = Math.max(kl, r - lo); ku = Math.max(ku, hi - r);
  }
  const W = 2 * kl + ku + 1;  // row q holds columns q - kl .. q + kl + ku
  const A = Array.from({ length: n }, () => new Float64Array(W));
  const X = Array.from({ length: n }, (_, r) => Float64Array.from(B[r]));
  for (let r = 0; r < n; r++) {
    const { first, coef } = rows[r];
    for (let j = 0; j < coef.length; j++) if (coef[j] !== 0) A[r][first + j - r + kl] += coef[j];
  }
  const tol = 1e-13 * big;
  for (let j = 0; j < n; j++) {
    const last = Math.min(n - 1, j + kl);
    let p = j, pv = Math.abs(A[j][kl]);
    for (let r = j + 1; r <= last; r++) {
      const v = Math.abs(A[r][j - r + kl]);
      if (v > pv) { pv = v; p = r; }
    }
    if (!(pv > tol)) return null;
    const cEnd = Math.min(n - 1, j + kl + ku);
    if (p !== j) {
      for (let c = j; c <= cEnd; c++) {
        const a = A[j][c - j + kl];
        A[j][c - j + kl] = A[p][c - p + kl];
        A[p][c - p + kl] = a;
      }
      const t = X[j]; X[j] = X[p]; X[p] = t;
    }
    const piv = A[j][kl], Aj = A[j], Xj = X[j];
    for (let r = j + 1; r <= last; r++) {
      const Ar = A[r], off = kl - r;
      const f = Ar[j + off] / piv;
      if (f === 0) continue;
      Ar[j + off] = 0;
      for (let c = j + 1; c <= cEnd; c++) Ar[c + off] -= f * Aj[c - j + kl];
      const Xr = X[r];
      for (let e = 0; e < d; e++) Xr[e] -= f * Xj[e];
    }
  }
  for (let j = n - 1; j >= 0; j--) {
    const Aj = A[j], Xj = X[j], cEnd = Math.min(n - 1, j + kl + ku);
    for (let c = j + 1; c <= cEnd; c++) {
      const a = Aj[c - j + kl];
      if (a !== 0) for (let e = 0; e < d; e++) Xj[e] -= a * X[c][e];
    }
    for (let e = 0; e < d; e++) Xj[e] /= Aj[kl];
  }
  return X;
}

// Weighted least squares on the band (rows sorted by first column, P + 1 coefficients each):
// Givens rotations into an upper-triangular R of bandwidth P + 1 (Lawson & Hanson ch. 27),
// then back substitution.  Null when R has a diagonal below 1e-13 of the largest entry.
export function bandLeastSquares(n, rows, B, d) {
  const w = P + 1;
  const R = Array.from({ length: n }, () => new Float64Array(w));
  const Z = Array.from({ length: n }, () => new Float64Array(d));
  let big = 0;
  const a = new Float64Array(w), z = new Float64Array(d);
  for (let r = 0; r < rows.length; r++) {
    const { first, coef } = rows[r];
    a.fill(0);
    for (let j = 0; j < coef.length; j++) { a[j] = coef[j]; big = Math.max(big, Math.abs(coef[j])); }
    for (let e = 0; e < d; e++) z[e] = B[r][e];
    // a[j] is the coefficient of column first + j; rotate it into R[first], R[first + 1], ...
    for (let c = first, s = 0; c < Math.min(n, first + w); c++, s++) {
      const x = a[0];
      if (x !== 0) {
        const Rc = R[c], h = Math.hypot(Rc[0], x), cs = Rc[0] / h, sn = x / h;
        for (let j = 0; j < w; j++) {
          const rv = Rc[j], av = a[j];
          Rc[j] = cs * rv + sn * av;
          a[j] = -sn * rv + cs * av;
        }
        const Zc = Z[c];
        for (let e = 0; e < d; e++) { const zv = Zc[e]; Zc[e] = cs * zv + sn * z[e]; z[e] = -sn * zv + cs * z[e]; }
      }
      // shift: a[0] is now zero; the next column's coefficient moves to a[0]
      for (let j = 0; j + 1 < w; j++) a[j] = a[j + 1];
      a[w - 1] = 0;
    }
  }
  const tol = 1e-13 * big;
  const X = Array.from({ length: n }, () => new Float64Array(d));
  for (let j = n - 1; j >= 0; j--) {
    const Rj = R[j];
    if (!(Math.abs(Rj[0]) > tol)) return null;
    for (let e = 0; e < d; e++) {
      let s = Z[j][e];
      for (let k = 1; k < w && j + k < n; k++) s -= Rj[k] * X[j + k][e];
      X[j][e] = s / Rj[0];
    }
  }
  return X;
}

// The input the library rejects (fairspline.generation._check_points): a reason, or null.
function pointsProblem(points, closed) {
  const m = points.length;
  if (m < (closed ? 3 : 2)) return `too few points (${m})`;
  const dim = points[0].length;
  for (const q of points) {
    if (q.length !== dim) return "points of mixed dimension";
    for (const v of q) if (!Number.isFinite(v)) return "a non-finite coordinate";
  }
  const same = (a, b) => a.every((v, j) => v === b[j]);
  for (let i = 1; i < m; i++) if (same(points[i], points[i - 1])) return `points ${i - 1} and ${i} repeat`;
  if (closed && same(points[0], points[m - 1])) return "the last point repeats the first";
  return null;
}

// The periodic system folded to m unknowns and interleaved (0, m-1, 1, m-2, ...) so that the
// cyclic band becomes an ordinary one: row/column of unknown j sits at position pos(j).
function interleave(m) {
  const pos = new Int32Array(m), order = new Int32Array(m);
  for (let j = 0; j < m; j++) {
    const q = 2 * j <= m - 1 ? 2 * j : 2 * (m - 1 - j) + 1;
    pos[j] = q; order[q] = j;
  }
  return { pos, order };
}

function foldedRows(rows, layout, closed) {
  // rows -> [{first, coef}] on the solve's columns; closed: unknown j % m, interleaved
  const { knots, nBasis, unknowns } = layout;
  const out = rows.map((row) => rowCoefficients(knots, nBasis, row));
  if (!closed) return out;
  const m = unknowns, { pos } = interleave(m);
  return out.map(({ first, coef }) => {
    const cols = new Map();
    for (let j = 0; j < coef.length; j++) {
      if (coef[j] === 0) continue;
      const c = pos[(first + j) % m];
      cols.set(c, (cols.get(c) || 0) + coef[j]);
    }
    const keys = [...cols.keys()];
    const lo = Math.min(...keys), hi = Math.max(...keys), coefs = new Float64Array(hi - lo + 1);
    for (const [c, v] of cols) coefs[c - lo] = v;
    return { first: lo, coef: coefs };
  });
}

function curveDocument(knots, cps, closed, unknowns) {
  const control = cps.map((q) => Array.from(q));
  if (closed) for (let j = 0; j < P; j++) control.push(control[j % unknowns].slice());
  return { format: "fairspline.curve", version: 1, degree: P, knots: Array.from(knots), control_points: control, closed: !!closed, meta: {} };
}

// Natural ends, or gradients [{index, vector}] in their place (four for a determined system),
// or closed: the curve fairspline.interpolate gives for the same input.  Returns
// {doc, system, n_equations, n_unknowns} or {why} where the page does not solve it.
export function interpolateLocal(points, { parametrization = "uniform", closed = false, gradients = [] } = {}) {
  const bad = pointsProblem(points, closed);
  if (bad) return { why: bad };
  const m = points.length, d = points[0].length;
  const t = parameters(points, parametrization, closed);
  const layout = knotLayout(t, parametrization, closed);
  const zero = new Float64Array(d);
  const rows = [], rhs = [];
  const put = (x, order, value, key) => { rows.push({ x, order, key }); rhs.push(value || zero); };
  if (closed) {
    // periodic: the position rows fix the m unknowns (gradients, if any, cannot move them)
    for (let i = 0; i < m; i++) put(t[i], 0, points[i], i);
  } else if (!gradients.length) {
    // natural_rows' band order: at each end, position, R'', R'''' nearest the end point
    put(t[0], 0, points[0], 0); put(t[0], 2, null, 0.1); put(t[0], 4, null, 0.2);
    for (let i = 1; i < m - 1; i++) put(t[i], 0, points[i], i);
    put(t[m - 1], 4, null, m - 1.2); put(t[m - 1], 2, null, m - 1.1); put(t[m - 1], 0, points[m - 1], m - 1);
  } else {
    const seen = new Set();
    for (const g of gradients) {
      if (!Number.isInteger(g.index) || g.index < 0 || g.index >= m || seen.has(g.index)) return { why: `gradient index ${g.index}` };
      if (!g.vector || g.vector.length !== d || !g.vector.every(Number.isFinite)) return { why: `gradient at ${g.index}` };
      seen.add(g.index);
    }
    if (gradients.length !== 4) return { why: `${gradients.length} gradients (not a square system)` };
    for (let i = 0; i < m; i++) put(t[i], 0, points[i], i);
    for (const g of gradients) put(t[g.index], 1, g.vector, g.index + 0.5);
  }
  let cols = foldedRows(rows, layout, closed);
  let B = rhs;
  const n = layout.unknowns;
  // band order: by first column (closed: rows follow their point's interleaved position)
  const idx = cols.map((_, r) => r);
  if (closed) {
    const { pos } = interleave(m);
    // row i couples unknowns i .. i+4 (basis i+5 vanishes at its first knot t_i): keyed by
    // the middle one, i+2, the largest coefficient lands on the diagonal
    idx.sort((a, b) => pos[(rows[a].key + 2) % m] - pos[(rows[b].key + 2) % m]);
  } else {
    idx.sort((a, b) => rows[a].key - rows[b].key);
  }
  cols = idx.map((r) => cols[r]);
  B = idx.map((r) => rhs[r]);
  if (cols.length !== n) return { why: "not a square system" };
  const X = bandSolve(n, cols, B, d);
  if (!X) return { why: "numerically singular" };
  let cps = X;
  if (closed) {
    const { order } = interleave(m);
    cps = new Array(m);
    for (let q = 0; q < m; q++) cps[order[q]] = X[q];
  }
  const system = closed && gradients.length ? "overdetermined" : "determined";
  return { doc: curveDocument(layout.knots, cps, closed, n), system, n_equations: rows.length + (closed ? gradients.length : 0), n_unknowns: n };
}

// fairspline.fit with unit weights (paper §3.2), least squares for m > 4 points (m = 4:
// determined, solved the same way); m < 4 is left to the server (minimum-energy solution).
export function fitLocal(points, gradients, { parametrization = "uniform" } = {}) {
  const bad = pointsProblem(points, false);
  if (bad) return { why: bad };
  const m = points.length, d = points[0].length;
  if (m < 4) return { why: `fit with ${m} points is underdetermined (the server solves it)` };
  if (!gradients || gradients.length !== m || !gradients.every((g) => g && g.length === d && g.every(Number.isFinite))) {
    return { why: "fit needs one gradient per point" };
  }
  const t = parameters(points, parametrization, false);
  const layout = knotLayout(t, parametrization, false);
  const rows = [], rhs = [];
  for (let i = 0; i < m; i++) {
    rows.push({ x: t[i], order: 0 }); rhs.push(points[i]);
    rows.push({ x: t[i], order: 1 }); rhs.push(gradients[i]);
  }
  const cols = foldedRows(rows, layout, false);
  const idx = cols.map((_, r) => r).sort((a, b) => cols[a].first - cols[b].first || a - b);
  const X = bandLeastSquares(layout.unknowns, idx.map((r) => cols[r]), idx.map((r) => rhs[r]), d);
  if (!X) return { why: "numerically rank-deficient" };
  const n = layout.unknowns;
  return { doc: curveDocument(layout.knots, X, false, n), system: m === 4 ? "determined" : "overdetermined", n_equations: 2 * m, n_unknowns: n };
}

// The editor's design (state.design in point mode) solved in the page: {doc, ...} or {why}.
// `indices` are the gradients method's resolved point indices (state.resolvedIndices()).
export function solveDesign(design, indices) {
  const pts = design.points;
  if (!pts.length) return { why: "no points" };
  if (pts[0].length !== 2) return { why: "a space design (its stations come from the server)" };
  if (design.method === "fit") return fitLocal(pts, design.fitGrads, { parametrization: design.parametrization });
  if (design.method === "gradients") {
    if (!indices) return { why: "no gradient indices" };
    const gradients = indices.map((i, k) => ({ index: i, vector: design.grads[k] }));
    return interpolateLocal(pts, { parametrization: design.parametrization, closed: design.closed, gradients });
  }
  if (design.method !== "natural") return { why: `method ${design.method}` };
  return interpolateLocal(pts, { parametrization: design.parametrization, closed: design.closed });
}
