// fairspline editor: the display's samples of a space curve.  Planar curves are sampled on the
// page (curvemath.js sample); a space curve's stations come from the server (/api/analyze:
// fairspline.space_profile, with its torsion and Frenet frame), in the same shape plus z, the
// binormal and tau, so the graphs read both alike.
import { api } from "/static/api.js";
import { makeCurve, sample } from "/static/curvemath.js";
import { state } from "/static/state.js";

// True for a fairspline.curve document of a space curve ([x, y, z] control points).
export const isSpace = (doc) => !!doc && doc.control_points.length > 0 && doc.control_points[0].length === 3;

const num = (v) => (v === null ? NaN : v);  // the API writes undefined values (NaN) as null

// m stations of the space curve `doc`, equally spaced in arc length; tau, the normal and the
// binormal are NaN where kappa counts as zero (the library's rule).  While a request runs the
// editor is not idle (state.sampling).
export async function spaceSamples(doc, m) {
  state.sampling++;
  try {
    const { profile: p } = await api("/api/analyze", { curve: doc, samples: m, analysis: false });
    const arr = (v) => Float64Array.from(v, num);
    const col = (rows, j) => Float64Array.from(rows, (r) => num(r[j]));
    return {
      m, dim: 3, perimeter: p.perimeter, radiusLimit: p.radius_limit,
      t: arr(p.t), s: arr(p.s), x: col(p.points, 0), y: col(p.points, 1), z: col(p.points, 2),
      nx: col(p.normals, 0), ny: col(p.normals, 1), nz: col(p.normals, 2),
      bx: col(p.binormals, 0), by: col(p.binormals, 1), bz: col(p.binormals, 2),
      kappa: arr(p.kappa), tau: arr(p.tau), radius: arr(p.radius), speed: arr(p.speed),
      knots: p.knot_s.map((s, i) => ({ s, x: p.knot_points[i][0], y: p.knot_points[i][1], z: p.knot_points[i][2] })),
    };
  } finally {
    state.sampling--;
  }
}

// {doc, c, report, samples} of a curve, planar or space; `count(c)` is the number of stations.
export async function curveEntry(doc, report, count) {
  const c = makeCurve(doc);
  const m = count(c);
  return { doc, c, report, samples: isSpace(doc) ? await spaceSamples(doc, m) : sample(c, m) };
}
