// Trimming (shapes/bake.hpp, trim_object; lang-spec/bake.md, "Trimming"):
// which parts of each patch of a baked CSG object are on the result's
// surface, and the static domain triangles of those parts.
//
// 1. Spans. Every parameterization region of the object's curves starts as
//    one span [lo, hi] of its parameterizing variable. Over a span the curve
//    is enclosed in a box by a parametric Krawczyk test, and its tangent by
//    implicit differentiation in interval arithmetic (paper appendix C):
//    x' = -(D_{-u_var}F)^-1 dF/du_var over the box. In each of the pair's
//    two patch domains the tangent's slopes against the span's chord give
//    the visibility quadrilateral c0, p_left, c1, p_right (paper Fig. 5,
//    both apices): by the mean value theorem the curve lies in it, and every
//    curve point is visible from either apex. A span is halved while the
//    enclosure fails, the tangent turns too far from the chord, an apex
//    leaves the domain, or two quadrilaterals of one patch overlap (exact
//    predicates). Quadrilaterals that still overlap at the depth limit are
//    curves that meet (three solids at a point): a diagnostic.
// 2. Curve vertices. Span ends are evaluated with the run time's Newton
//    evaluator; ends that are one 3D point (a region's joint with the next
//    region of its curve, a piece's end on a patch edge and the linked
//    piece's start) become one shared CurveVertex. In a patch domain an end
//    within 1e-9 of the domain's extent from an edge is put on the edge; on
//    a periodic seam a vertex is present at both ends (so that both sides
//    of the seam are cut at the same points).
// 3. Regions. A patch's domain rectangle, the quadrilaterals' edges and the
//    boundary points are triangulated (CGAL constrained Delaunay, exact
//    predicates); the faces connected without crossing a constraint are the
//    regions: one per quadrilateral, and the regions between them.
// 4. Classification (where-the-paper-is-silent.md section 4). A region's
//    membership in each other solid S of the object: at a span of a curve
//    with S bounding it, the local test sign(dot(J_P d, n_S)) with d the
//    domain direction into the region; elsewhere the winding number of S
//    about a point of the region (winding_number, 0 or 1 within 0.1, or a
//    diagnostic). The object's CSG tree then decides: with the other
//    memberships fixed, the region is on the result's surface iff the
//    result differs with P's own solid in and out; flipped iff the result
//    is on the outside of P's solid (a subtracted solid's kept part).
// 5. Output. A kept region's faces are simple triangles; a span between a
//    kept and a dropped region gives the curve triangle on the kept side
//    (apex, c0, c1); a span between two kept regions (a curve that is
//    irrelevant there) gives its quadrilateral as two simple triangles.
//
// CGAL's headers are slow to compile: they stay in this translation unit.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "internal.hpp"
#include "shapes/trim.hpp"

#include <map>
#include <numeric>
#include <queue>
#include <sstream>

namespace shapes::bake {

using namespace detail;

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Pt = K::Point_2;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, K>;
using Fb0 = CGAL::Constrained_triangulation_face_base_2<K>;
using Fb = CGAL::Triangulation_face_base_with_info_2<int, K, Fb0>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT =
    CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::No_constraint_intersection_tag>;

using V2 = std::array<double, 2>;
using V3 = std::array<double, 3>;

V3 cross(const V3& a, const V3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const V3& a, const V3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double norm(const V3& a) {
    return std::sqrt(dot(a, a));
}

// The run time's curve kernel over the module's point kernels.
struct PointKernel {
    const Module* m;
    void fj(uint32_t pair, const double* u, double* F, double (*J)[4]) const {
        m->kernels.pair_FJ(int(pair), u, F, J);
    }
    void point(uint32_t pair, const double* u, double* P) const {
        m->kernels.patch_eval(m->pairs[pair].a, u[0], u[1], P);
    }
};

// The tangent of the curve at a point, d u / d u_var (u_var's entry 1), by
// implicit differentiation in double (point kernels, round to nearest).
bool point_tangent(const Module& m, uint32_t pair, int var, const std::array<double, 4>& u,
                   std::array<double, 4>& T) {
    double F[3], J[3][4];
    m.kernels.pair_FJ(int(pair), u.data(), F, J);
    double A[3][3], b[3];
    int dep[3], n = 0;
    for (int j = 0; j < 4; ++j)
        if (j != var) dep[n++] = j;
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) A[i][k] = J[i][dep[k]];
        b[i] = -J[i][var];
    }
    const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                       A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                       A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    if (!(std::fabs(det) > 0) || !std::isfinite(det)) return false;
    T[var] = 1;
    for (int k = 0; k < 3; ++k) {
        double M[3][3];
        for (int i = 0; i < 3; ++i)
            for (int c = 0; c < 3; ++c) M[i][c] = c == k ? b[i] : A[i][c];
        const double dk = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                          M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                          M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
        T[dep[k]] = dk / det;
    }
    return std::isfinite(T[0] + T[1] + T[2] + T[3]);
}

// Enclosure of the curve's tangent over the span: every u'(t), t in [t0, t1],
// of the curve through the box. False when the enclosure or the bound fails.
// Holds its own RoundingGuard.
bool tangent_enclosure(const Module& m, uint32_t pair, int var, double t0, double t1,
                       const std::array<std::array<double, 4>, 3>& pts,
                       std::array<Interval, 4>& T) {
    shapes::RoundingGuard rounding;
    int dep[3], n = 0;
    for (int j = 0; j < 4; ++j)
        if (j != var) dep[n++] = j;
    // The box: the hull of the points at t0, t1 and the midpoint, inflated.
    Vec3 X;
    for (int k = 0; k < 3; ++k) {
        double lo = INFINITY, hi = -INFINITY;
        for (const auto& p : pts) lo = std::fmin(lo, p[dep[k]]), hi = std::fmax(hi, p[dep[k]]);
        if (!std::isfinite(lo) || !std::isfinite(hi)) return false;
        const double w = hi - lo, e = 0.25 * w + 1e-12 * (1 + std::fabs(lo) + std::fabs(hi));
        X[k] = Interval(-((-lo) + e), hi + e);
    }
    const Interval I(t0, t1);
    bool proven = false;
    Interval J[3][4], F[3];
    for (int attempt = 0; attempt < 8 && !proven; ++attempt) {
        // Krawczyk in mean-value form over the parameter too:
        //   K = x~ - C F(t~, x~) - (C b) (I - t~) + (Id - C A) (X - x~),
        // with A = D_{-u_var}F and b = dF/du_var over I x X. K inside X
        // proves one curve point in X for every t in I. (C b) is formed before
        // it is multiplied by the one interval I - t~, so that the rows keep
        // their correlation: evaluating F over I directly mixes the rows'
        // widths through C, and the box never closes.
        Interval u[4];
        u[var] = I;
        double xm[3];
        for (int k = 0; k < 3; ++k) u[dep[k]] = X[k];
        m.kernels.pair_FJ_iv(int(pair), u, F, J);
        const Mat3 A = drop_column(J, var);
        PMat3 C;
        if (!mid_inverse(A, C)) return false;
        const double tm = mid(I);
        u[var] = Interval(tm);
        for (int k = 0; k < 3; ++k) xm[k] = mid(X[k]), u[dep[k]] = Interval(xm[k]);
        Interval Fm[3];
        m.kernels.pair_F_iv(int(pair), u, Fm);
        const Mat3 E = residual_matrix(C, A);
        Vec3 d, Fv{Fm[0], Fm[1], Fm[2]}, bcol{J[0][var], J[1][var], J[2][var]};
        for (int k = 0; k < 3; ++k) d[k] = X[k] - Interval(xm[k]);
        const Vec3 CF = mul(C, Fv), Ed = mul(E, d), Cb = mul(C, bcol);
        const Interval dt = I - Interval(tm);
        Vec3 Kx;
        bool inside = true;
        for (int k = 0; k < 3; ++k) {
            Kx[k] = Interval(xm[k]) - CF[k] - Cb[k] * dt + Ed[k];
            if (is_nan(Kx[k]) || !finite(Kx[k])) return false;
            inside &= Kx[k].lo > X[k].lo && Kx[k].hi < X[k].hi;
        }
        if (debugging() && std::getenv("SHAPES_TRIM_TRACE"))
            std::fprintf(stderr,
                         "krawczyk pair %u var %d [%g, %g] attempt %d: X %g %g %g K %g %g %g .. %g "
                         "%g %g / %g %g %g\n",
                         pair, var, t0, t1, attempt, width(X[0]), width(X[1]), width(X[2]),
                         Kx[0].lo, Kx[1].lo, Kx[2].lo, Kx[0].hi, Kx[1].hi, Kx[2].hi, X[0].lo,
                         X[1].lo, X[2].lo);
        if (inside) {
            proven = true;
            for (int k = 0; k < 3; ++k) X[k] = Kx[k];
            for (int k = 0; k < 3; ++k) u[dep[k]] = X[k];
            m.kernels.pair_FJ_iv(int(pair), u, F, J);
        } else {
            // Epsilon-inflation of K itself (a hull with X would keep the
            // first guess's slack in the coordinates that move along the
            // curve, and their slack feeds the others' through E).
            for (int k = 0; k < 3; ++k) {
                const double e = width(Kx[k]) * 0.125 +
                                 1e-13 * (1 + std::fmax(std::fabs(Kx[k].lo), std::fabs(Kx[k].hi)));
                X[k] = Interval(-((-Kx[k].lo) + e), Kx[k].hi + e);
            }
        }
    }
    if (!proven) return false;
    // The box must hold the Newton points the chord and the fan are drawn
    // from: X was rebuilt around K after a failed attempt, and the unique
    // curve point of X is only theirs if they lie in it.
    // (To Newton's accuracy: a coordinate that is constant along the curve
    // has a box as narrow as its rounding, and the point lies beside it.)
    for (const auto& p : pts)
        for (int k = 0; k < 3; ++k) {
            const double x = p[size_t(dep[k])], slack = 1e-10 * (1 + std::fabs(x));
            if (!(x >= X[size_t(k)].lo - slack && x <= X[size_t(k)].hi + slack)) return false;
        }
    // x' solves A x' = -b: with C = mid(A)^-1, x' = -C b + (Id - C A) x', so
    // |x'| <= |C b| / (1 - |Id - C A|), and x' lies in r + E X' for any
    // enclosure X'.
    const Mat3 A = drop_column(J, var);
    PMat3 C;
    if (!mid_inverse(A, C)) return false;
    const Mat3 E = residual_matrix(C, A);
    const double q = norm_inf(E);
    if (!(q < 1)) return false;
    Vec3 b{-J[0][var], -J[1][var], -J[2][var]};
    const Vec3 r = mul(C, b);
    const double den = -(q - 1.0); // 1 - q rounded down
    const double R = norm_inf(r) / den;
    if (!std::isfinite(R)) return false;
    Vec3 D{Interval(-R, R), Interval(-R, R), Interval(-R, R)};
    for (int it = 0; it < 3; ++it) {
        const Vec3 ED = mul(E, D);
        for (int k = 0; k < 3; ++k) D[k] = intersect(r[k] + ED[k], D[k]);
    }
    T[var] = Interval(1.0);
    for (int k = 0; k < 3; ++k) {
        if (is_nan(D[k])) return false;
        T[dep[k]] = D[k];
    }
    return true;
}

// The slopes of tangent T (2D, in a patch domain) against chord e: the
// range of (T . e_perp) / (T . e), false where T . e is not positive.
bool chord_slopes(const std::array<Interval, 2>& T, const V2& e, double& smin, double& smax) {
    shapes::RoundingGuard rounding;
    const Interval along = T[0] * Interval(e[0]) + T[1] * Interval(e[1]);
    const Interval perp = T[1] * Interval(e[0]) - T[0] * Interval(e[1]);
    if (!(along.lo > 0) || is_nan(perp)) return false;
    const Interval s = perp / along;
    if (is_nan(s) || !finite(s)) return false;
    smin = s.lo, smax = s.hi;
    return true;
}

struct SpanKey {
    uint32_t region;
    double t;
    bool operator<(const SpanKey& o) const {
        return region < o.region || (region == o.region && t < o.t);
    }
};

// A span in one patch domain: its ends (domain vertex indices) and apices.
struct SideQuad {
    uint32_t c0 = 0, c1 = 0; // indices into the patch's vertices
    V2 left{}, right{};      // the apices
};

struct SpanWork {
    uint32_t region = 0, curve = 0, pair = 0;
    int var = 0, depth = 0;
    int flatten = 0; // the apex cone's minimum slope is min_slope / 4^flatten
    double t0 = 0, t1 = 0;
    bool split = false, flatter = false;
    std::array<Interval, 4> T{}; // tangent enclosure
    bool tangent_ok = false;
    std::array<double, 4> mid_u{}; // the curve point at the middle
    bool mid_ok = false;
};

struct PatchVertex {
    V2 uv{};
    uint32_t curve_vertex = trim::none;
};

// What one patch of the object collects.
struct PatchWork {
    int patch = -1;
    std::vector<PatchVertex> vertices;
    std::vector<std::pair<uint32_t, int>> spans; // (span index, side)
    std::vector<SideQuad> quads;                 // parallel to spans
};

bool quads_overlap(const std::array<Pt, 4>& a, const std::array<Pt, 4>& b) {
    for (int i = 0; i < 4; ++i) {
        const K::Segment_2 sa(a[i], a[(i + 1) % 4]);
        for (int j = 0; j < 4; ++j) {
            const K::Segment_2 sb(b[j], b[(j + 1) % 4]);
            // A shared end point is allowed, collinear overlap beyond it is not.
            const Pt* shared = nullptr;
            const Pt *oa = nullptr, *ob = nullptr;
            if (sa.source() == sb.source())
                shared = &sa.source(), oa = &sa.target(), ob = &sb.target();
            if (sa.source() == sb.target())
                shared = &sa.source(), oa = &sa.target(), ob = &sb.source();
            if (sa.target() == sb.source())
                shared = &sa.target(), oa = &sa.source(), ob = &sb.target();
            if (sa.target() == sb.target())
                shared = &sa.target(), oa = &sa.source(), ob = &sb.source();
            if (shared) {
                if (*oa == *ob) return true;
                if (CGAL::orientation(*shared, *oa, *ob) == CGAL::COLLINEAR &&
                    CGAL::angle(*oa, *shared, *ob) == CGAL::ACUTE)
                    return true;
                continue;
            }
            if (CGAL::do_intersect(sa, sb)) return true;
        }
    }
    auto inside = [](const std::array<Pt, 4>& q, const Pt& p) {
        for (const Pt& v : q)
            if (v == p) return false;
        return CGAL::bounded_side_2(q.begin(), q.end(), p, K()) == CGAL::ON_BOUNDED_SIDE;
    };
    for (const Pt& p : b)
        if (inside(a, p)) return true;
    for (const Pt& p : a)
        if (inside(b, p)) return true;
    return false;
}

std::string fmt_uv(const V2& uv) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "(%.6g, %.6g)", uv[0], uv[1]);
    return buf;
}

// Gauss-Legendre nodes and weights on [0, 1], 4 points.
constexpr double kGaussX[4] = {0.06943184420297371, 0.33000947820757187, 0.6699905217924281,
                               0.9305681557970263};
constexpr double kGaussW[4] = {0.17392742256872692, 0.32607257743127307, 0.32607257743127307,
                               0.17392742256872692};

double solid_angle_cell(const Module& m, int patch, double sign, const V3& x, double u0, double u1,
                        double v0, double v1, int depth) {
    // Refine where x is near the cell: compare the cell's 3D size with the
    // distance from x to its middle.
    double P[3], Q[3];
    m.kernels.patch_eval(patch, 0.5 * (u0 + u1), 0.5 * (v0 + v1), P);
    double size = 0;
    const double cu[4] = {u0, u1, u0, u1}, cv[4] = {v0, v0, v1, v1};
    for (int c = 0; c < 4; ++c) {
        m.kernels.patch_eval(patch, cu[c], cv[c], Q);
        size = std::fmax(size, norm({Q[0] - P[0], Q[1] - P[1], Q[2] - P[2]}));
    }
    const double dist = norm({P[0] - x[0], P[1] - x[1], P[2] - x[2]});
    if (depth < 9 && dist < 4 * size) {
        const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
        return solid_angle_cell(m, patch, sign, x, u0, um, v0, vm, depth + 1) +
               solid_angle_cell(m, patch, sign, x, um, u1, v0, vm, depth + 1) +
               solid_angle_cell(m, patch, sign, x, u0, um, vm, v1, depth + 1) +
               solid_angle_cell(m, patch, sign, x, um, u1, vm, v1, depth + 1);
    }
    double s = 0;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            const double u = u0 + (u1 - u0) * kGaussX[i], v = v0 + (v1 - v0) * kGaussX[j];
            double F[3], Fu[3], Fv[3];
            m.kernels.patch_eval(patch, u, v, F);
            m.kernels.patch[size_t(patch)].d1(u, v, Fu, Fv);
            const V3 r{F[0] - x[0], F[1] - x[1], F[2] - x[2]};
            const V3 n = cross({Fu[0], Fu[1], Fu[2]}, {Fv[0], Fv[1], Fv[2]});
            const double d = norm(r);
            if (!(d > 0)) continue;
            s += kGaussW[i] * kGaussW[j] * dot(r, n) / (d * d * d);
        }
    return sign * s * (u1 - u0) * (v1 - v0);
}

} // namespace

// The solid's volume by the divergence theorem, V = 1/3 sum of the integral
// of P . n over its patches (Gauss-Legendre on 8 x 8 cells a patch), with
// each patch's normal oriented as the patch says: negative when the solid's
// normals point inward.
double solid_volume(const Module& m, int solid) {
    double total = 0;
    for (int p = 0; p < int(m.patches.size()); ++p) {
        const PatchDesc& d = m.patches[size_t(p)];
        if (d.solid != solid || !m.kernels.patch[size_t(p)].d1) continue;
        const double sign = d.flip ? -1.0 : 1.0;
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j) {
                const double u0 = d.lo[0] + (d.hi[0] - d.lo[0]) * i / 8.0;
                const double u1 = d.lo[0] + (d.hi[0] - d.lo[0]) * (i + 1) / 8.0;
                const double v0 = d.lo[1] + (d.hi[1] - d.lo[1]) * j / 8.0;
                const double v1 = d.lo[1] + (d.hi[1] - d.lo[1]) * (j + 1) / 8.0;
                for (int a = 0; a < 4; ++a)
                    for (int b = 0; b < 4; ++b) {
                        const double u = u0 + (u1 - u0) * kGaussX[a],
                                     v = v0 + (v1 - v0) * kGaussX[b];
                        double F[3], Fu[3], Fv[3];
                        m.kernels.patch_eval(p, u, v, F);
                        m.kernels.patch[size_t(p)].d1(u, v, Fu, Fv);
                        const V3 n = cross({Fu[0], Fu[1], Fu[2]}, {Fv[0], Fv[1], Fv[2]});
                        const double f = dot({F[0], F[1], F[2]}, n);
                        if (std::isfinite(f))
                            total += sign * kGaussW[a] * kGaussW[b] * f * (u1 - u0) * (v1 - v0);
                    }
            }
    }
    return total / 3;
}

double winding_number(const Module& m, int solid, const std::array<double, 3>& x) {
    double total = 0;
    for (int p = 0; p < int(m.patches.size()); ++p) {
        const PatchDesc& d = m.patches[size_t(p)];
        if (d.solid != solid || !m.kernels.patch[size_t(p)].d1) continue;
        const double sign = d.flip ? -1.0 : 1.0;
        // A 4 x 4 grid of cells to start with.
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                const double u0 = d.lo[0] + (d.hi[0] - d.lo[0]) * i / 4.0;
                const double u1 = i == 3 ? d.hi[0] : d.lo[0] + (d.hi[0] - d.lo[0]) * (i + 1) / 4.0;
                const double v0 = d.lo[1] + (d.hi[1] - d.lo[1]) * j / 4.0;
                const double v1 = j == 3 ? d.hi[1] : d.lo[1] + (d.hi[1] - d.lo[1]) * (j + 1) / 4.0;
                total += solid_angle_cell(m, p, sign, x, u0, u1, v0, v1, 0);
            }
    }
    return total / (4 * M_PI);
}

namespace {

class Trimmer {
  public:
    Trimmer(const Module& m, int object, const curve::CurveSet& cs, const TrimOptions& o)
        : m_(m), object_(object), cs_(cs), o_(o), kernel_{&m} {}

    TrimResult run();

  private:
    bool eval_at(uint32_t region, double t, curve::CurvePoint& out);
    void collect_solids(int node);
    bool csg_eval(int node, int own_solid, bool own_in, const std::vector<signed char>& in) const;
    bool build_spans();
    bool build_patch(PatchWork& pw, trim::TrimSet& ts);
    V2 side_uv(const std::array<double, 4>& u, int side, int patch) const;
    void fail(const std::string& s) { out_.diagnostics.push_back(s); }

    const Module& m_;
    int object_;
    const curve::CurveSet& cs_;
    TrimOptions o_;
    PointKernel kernel_;
    TrimResult out_;
    std::vector<int> solids_;        // leaf solids of the object
    std::vector<uint32_t> curve_of_; // region -> curve
    std::map<SpanKey, curve::CurvePoint> points_;
    std::vector<SpanWork> spans_;
    std::vector<PatchWork> patches_;
    std::vector<int> work_of_; // patch -> index into patches_, -1
    // Curve vertices: span ends clustered by their 3D point.
    std::vector<trim::CurveVertex> cvs_;
    std::map<SpanKey, uint32_t> cv_of_;
    std::map<uint32_t, uint32_t> span_out_; // spans_ index -> TrimSet::spans index
    std::array<size_t, 6> split_why_{};     // halvings by cause (SHAPES_BAKE_DEBUG)
    // Each solid's interval bounding box (the hull of its patches' bounds on a
    // 4 x 4 grid of their domains): a point outside it is outside the solid.
    std::vector<std::array<double, 6>> bounds_;
    bool inside_solid(int S, const V3& x, const std::string& patch, const V2& uv, bool& ok);
};

bool Trimmer::inside_solid(int S, const V3& x, const std::string& patch, const V2& uv, bool& ok) {
    ++out_.stats.global_tests;
    if (bounds_.empty()) {
        bounds_.assign(m_.patches.empty() ? 0 : size_t(solids_.back() + 1),
                       {INFINITY, -INFINITY, INFINITY, -INFINITY, INFINITY, -INFINITY});
        for (int p = 0; p < int(m_.patches.size()); ++p) {
            const PatchDesc& d = m_.patches[size_t(p)];
            if (d.solid < 0 || size_t(d.solid) >= bounds_.size() ||
                !m_.kernels.patch[size_t(p)].eval_iv)
                continue;
            auto& b = bounds_[size_t(d.solid)];
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j) {
                    const double u0 = d.lo[0] + (d.hi[0] - d.lo[0]) * i / 4.0;
                    const double u1 =
                        i == 3 ? d.hi[0] : d.lo[0] + (d.hi[0] - d.lo[0]) * (i + 1) / 4.0;
                    const double v0 = d.lo[1] + (d.hi[1] - d.lo[1]) * j / 4.0;
                    const double v1 =
                        j == 3 ? d.hi[1] : d.lo[1] + (d.hi[1] - d.lo[1]) * (j + 1) / 4.0;
                    Interval P[3];
                    m_.kernels.patch_eval_iv(p, Interval(u0, u1), Interval(v0, v1), P);
                    for (int k = 0; k < 3; ++k) {
                        const bool bad = is_nan(P[k]);
                        b[size_t(2 * k)] = bad ? -INFINITY : std::fmin(b[size_t(2 * k)], P[k].lo);
                        b[size_t(2 * k + 1)] =
                            bad ? INFINITY : std::fmax(b[size_t(2 * k + 1)], P[k].hi);
                    }
                }
        }
    }
    const auto& b = bounds_[size_t(S)];
    if (x[0] < b[0] || x[0] > b[1] || x[1] < b[2] || x[1] > b[3] || x[2] < b[4] || x[2] > b[5])
        return false;
    ++out_.stats.winding_numbers;
    const double w = winding_number(m_, S, x);
    if (!(std::fabs(w - std::round(w)) < 0.1) || !(std::round(w) == 0 || std::round(w) == 1)) {
        std::ostringstream os;
        os << "trim: patch " << patch << ": the winding number of solid " << S
           << " about the point at " << fmt_uv(uv) << " is " << w
           << ", not 0 or 1: the solid is not closed, or the point is too near its surface "
              "without a certified curve; check that the solid's patches close up";
        fail(os.str());
        ok = false;
        return false;
    }
    return std::round(w) == 1;
}

bool Trimmer::eval_at(uint32_t region, double t, curve::CurvePoint& out) {
    const auto it = points_.find({region, t});
    if (it != points_.end()) {
        out = it->second;
        return out.status == curve::Status::Converged;
    }
    out = curve::evaluate(cs_, curve_of_[region], region, t, kernel_);
    points_.emplace(SpanKey{region, t}, out);
    return out.status == curve::Status::Converged;
}

void Trimmer::collect_solids(int node) {
    if (node < 0 || node >= int(m_.csg.size())) return;
    const CsgDesc& c = m_.csg[size_t(node)];
    if (c.op == CsgOp::leaf) {
        if (c.solid >= 0) solids_.push_back(c.solid);
        return;
    }
    collect_solids(c.left);
    collect_solids(c.right);
}

bool Trimmer::csg_eval(int node, int own_solid, bool own_in,
                       const std::vector<signed char>& in) const {
    const CsgDesc& c = m_.csg[size_t(node)];
    switch (c.op) {
    case CsgOp::leaf:
        return c.solid == own_solid ? own_in : in[size_t(c.solid)] > 0;
    case CsgOp::union_:
        return csg_eval(c.left, own_solid, own_in, in) || csg_eval(c.right, own_solid, own_in, in);
    case CsgOp::intersection:
        return csg_eval(c.left, own_solid, own_in, in) && csg_eval(c.right, own_solid, own_in, in);
    case CsgOp::difference:
        return csg_eval(c.left, own_solid, own_in, in) && !csg_eval(c.right, own_solid, own_in, in);
    }
    return false;
}

V2 Trimmer::side_uv(const std::array<double, 4>& u, int side, int patch) const {
    const PatchDesc& d = m_.patches[size_t(patch)];
    V2 uv{u[size_t(2 * side)], u[size_t(2 * side + 1)]};
    // Ends within 1e-9 of the domain's extent from an edge go on the edge.
    for (int k = 0; k < 2; ++k) {
        const double tol = 1e-9 * (d.hi[k] - d.lo[k]);
        if (std::fabs(uv[k] - d.lo[k]) <= tol) uv[k] = d.lo[k];
        if (std::fabs(uv[k] - d.hi[k]) <= tol) uv[k] = d.hi[k];
    }
    return uv;
}

// Steps 1 and 2: the spans, halved until every quadrilateral is valid, and
// the curve vertices.
bool Trimmer::build_spans() {
    // Initial spans: one per region.
    for (uint32_t c = 0; c < cs_.curves.size(); ++c)
        for (uint32_t r = cs_.curves[c].first_region;
             r < cs_.curves[c].first_region + cs_.curves[c].region_count; ++r) {
            SpanWork s;
            s.region = r, s.curve = c, s.pair = cs_.curves[c].pair;
            s.var = cs_.regions[r].var;
            s.t0 = cs_.regions[r].lo, s.t1 = cs_.regions[r].hi;
            spans_.push_back(s);
        }
    // Two evaluations of one point (a region's joint, a piece's end and the
    // next piece's start) agree to Newton's tolerance times the conditioning,
    // which far from the origin is set by the coordinates' own precision
    // (curve::absolute_tolerance).
    const double tol3 = std::fmax(1e-9 * cs_.scale, 1e4 * curve::absolute_tolerance(cs_, {}));
    for (int round = 0;; ++round) {
        // Evaluate the ends and the middles, and the tangent enclosures.
        for (SpanWork& s : spans_) {
            if (s.tangent_ok) continue;
            curve::CurvePoint a, b, c;
            const double tm = 0.5 * s.t0 + 0.5 * s.t1;
            if (!eval_at(s.region, s.t0, a) || !eval_at(s.region, s.t1, b) ||
                !eval_at(s.region, tm, c)) {
                std::ostringstream os;
                os << "trim: the curve of pair " << s.pair << " ("
                   << m_.patches[size_t(m_.pairs[s.pair].a)].name << " with "
                   << m_.patches[size_t(m_.pairs[s.pair].b)].name
                   << ") did not converge from its certified start in [" << s.t0 << ", " << s.t1
                   << "]: a bake bug; run `shapesc bake --verify 100000` on the model and report "
                      "it";
                fail(os.str());
                return false;
            }
            s.mid_u = c.u, s.mid_ok = true;
            s.tangent_ok = tangent_enclosure(m_, s.pair, s.var, s.t0, s.t1, {a.u, b.u, c.u}, s.T);
        }
        // Curve vertices: every span end, clustered by its 3D point (max norm).
        cvs_.clear();
        cv_of_.clear();
        std::vector<std::pair<SpanKey, curve::CurvePoint>> ends;
        for (const SpanWork& s : spans_)
            for (double t : {s.t0, s.t1}) {
                const SpanKey k{s.region, t};
                if (cv_of_.count(k)) continue;
                cv_of_[k] = 0;
                ends.push_back({k, points_.at(k)});
            }
        std::sort(ends.begin(), ends.end(),
                  [](const auto& a, const auto& b) { return a.second.p[0] < b.second.p[0]; });
        std::vector<uint32_t> cluster(ends.size(), trim::none);
        for (size_t i = 0; i < ends.size(); ++i) {
            if (cluster[i] != trim::none) continue;
            cluster[i] = uint32_t(cvs_.size());
            trim::CurveVertex v;
            v.region = ends[i].first.region, v.t = ends[i].first.t;
            v.u = ends[i].second.u, v.p = ends[i].second.p;
            cvs_.push_back(v);
            for (size_t j = i + 1; j < ends.size() && ends[j].second.p[0] <= v.p[0] + tol3; ++j) {
                if (cluster[j] != trim::none) continue;
                const auto& q = ends[j].second.p;
                if (std::fabs(q[1] - v.p[1]) <= tol3 && std::fabs(q[2] - v.p[2]) <= tol3)
                    cluster[j] = cluster[i];
            }
        }
        for (size_t i = 0; i < ends.size(); ++i) cv_of_[ends[i].first] = cluster[i];

        // Per patch: the vertices (ends in its domain, one per curve vertex
        // and place) and the quadrilaterals.
        patches_.clear();
        work_of_.assign(m_.patches.size(), -1);
        bool any_split = false;
        for (uint32_t si = 0; si < spans_.size(); ++si) {
            SpanWork& s = spans_[si];
            const PairDesc& pd = m_.pairs[s.pair];
            for (int side = 0; side < 2; ++side) {
                const int patch = side == 0 ? pd.a : pd.b;
                if (work_of_[size_t(patch)] < 0) {
                    work_of_[size_t(patch)] = int(patches_.size());
                    patches_.push_back({});
                    patches_.back().patch = patch;
                }
                PatchWork& pw = patches_[size_t(work_of_[size_t(patch)])];
                auto vertex = [&](double t) {
                    const uint32_t cv = cv_of_.at({s.region, t});
                    const V2 uv = side_uv(points_.at({s.region, t}).u, side, patch);
                    const PatchDesc& d = m_.patches[size_t(patch)];
                    const double tol = 1e-9 * std::fmax(d.hi[0] - d.lo[0], d.hi[1] - d.lo[1]);
                    for (uint32_t i = 0; i < pw.vertices.size(); ++i)
                        if (pw.vertices[i].curve_vertex == cv &&
                            std::fabs(pw.vertices[i].uv[0] - uv[0]) <= tol &&
                            std::fabs(pw.vertices[i].uv[1] - uv[1]) <= tol)
                            return i;
                    pw.vertices.push_back({uv, cv});
                    return uint32_t(pw.vertices.size() - 1);
                };
                SideQuad q;
                q.c0 = vertex(s.t0), q.c1 = vertex(s.t1);
                pw.spans.push_back({si, side});
                bool ok = s.tangent_ok;
                int why = ok ? 0 : 1;
                if (ok) {
                    const V2 c0 = pw.vertices[q.c0].uv, c1 = pw.vertices[q.c1].uv;
                    const V2 e{c1[0] - c0[0], c1[1] - c0[1]};
                    double smin = 0, smax = 0;
                    ok = (e[0] != 0 || e[1] != 0) &&
                         chord_slopes({s.T[size_t(2 * side)], s.T[size_t(2 * side + 1)]}, e, smin,
                                      smax);
                    if (!ok) why = 2;
                    if (ok) {
                        // The slopes widened by a fraction of their spread,
                        // then to at least +-delta (triangles with some
                        // height); delta shrinks where an apex would leave
                        // the domain (a curve that meets a domain edge or a
                        // seam at a small angle).
                        const double spread = smax - smin;
                        smax += o_.slope_margin * spread + 1e-12;
                        smin -= o_.slope_margin * spread + 1e-12;
                        ok = smax <= o_.max_slope && smin >= -o_.max_slope;
                        if (!ok) why = 3;
                        const PatchDesc& d = m_.patches[size_t(patch)];
                        bool inside = false;
                        for (double delta = std::ldexp(o_.min_slope, -2 * s.flatten);
                             ok && !inside && delta >= o_.min_slope / 1024; delta /= 4) {
                            const double hi = std::fmax(smax, delta), lo = std::fmin(smin, -delta);
                            const double au = -lo / (hi - lo), bu = hi * au;
                            const double al = hi / (hi - lo), bl = lo * al;
                            q.left = {c0[0] + au * e[0] - bu * e[1], c0[1] + au * e[1] + bu * e[0]};
                            q.right = {c0[0] + al * e[0] - bl * e[1],
                                       c0[1] + al * e[1] + bl * e[0]};
                            inside = true;
                            for (const V2& p : {q.left, q.right})
                                for (int k = 0; k < 2; ++k)
                                    inside &= p[k] > d.lo[k] && p[k] < d.hi[k];
                        }
                        if (ok && !inside) why = 4;
                        ok = ok && inside;
                    }
                }
                pw.quads.push_back(q);
                if (!ok) {
                    ++split_why_[size_t(why)];
                    if (debugging() && s.depth >= o_.max_span_depth - 1)
                        std::fprintf(stderr,
                                     "trim: split pair %u region %u [%.17g, %.17g] side %d: "
                                     "tangent %d c0 (%.17g, %.17g) c1 (%.17g, %.17g) left (%g, "
                                     "%g) right (%g, %g)\n",
                                     s.pair, s.region, s.t0, s.t1, side, int(s.tangent_ok),
                                     pw.vertices[q.c0].uv[0], pw.vertices[q.c0].uv[1],
                                     pw.vertices[q.c1].uv[0], pw.vertices[q.c1].uv[1], q.left[0],
                                     q.left[1], q.right[0], q.right[1]);
                    s.split = true;
                }
            }
        }
        // Quadrilaterals of one patch must not overlap.
        std::vector<std::string> meets;
        for (PatchWork& pw : patches_) {
            const size_t n = pw.spans.size();
            std::vector<std::array<Pt, 4>> poly(n);
            std::vector<std::array<double, 4>> box(n);
            for (size_t i = 0; i < n; ++i) {
                const SideQuad& q = pw.quads[i];
                const V2 c0 = pw.vertices[q.c0].uv, c1 = pw.vertices[q.c1].uv;
                poly[i] = {Pt(c0[0], c0[1]), Pt(q.right[0], q.right[1]), Pt(c1[0], c1[1]),
                           Pt(q.left[0], q.left[1])};
                box[i] = {INFINITY, -INFINITY, INFINITY, -INFINITY};
                for (const Pt& p : poly[i])
                    box[i] = {std::fmin(box[i][0], p.x()), std::fmax(box[i][1], p.x()),
                              std::fmin(box[i][2], p.y()), std::fmax(box[i][3], p.y())};
            }
            std::vector<size_t> order(n);
            std::iota(order.begin(), order.end(), size_t(0));
            std::sort(order.begin(), order.end(),
                      [&](size_t a, size_t b) { return box[a][0] < box[b][0]; });
            for (size_t ii = 0; ii < n; ++ii) {
                const size_t i = order[ii];
                for (size_t jj = ii + 1; jj < n && box[order[jj]][0] <= box[i][1]; ++jj) {
                    const size_t j = order[jj];
                    if (box[j][2] > box[i][3] || box[j][3] < box[i][2]) continue;
                    SpanWork& a = spans_[pw.spans[i].first];
                    SpanWork& b = spans_[pw.spans[j].first];
                    if (a.split && b.split) continue;
                    if (!a.tangent_ok || !b.tangent_ok) continue;
                    if (!quads_overlap(poly[i], poly[j])) continue;
                    // Flatter cones first (curves close side by side, such
                    // as a groove's two walls), then shorter spans.
                    if (a.flatten < 3 || b.flatten < 3) {
                        if (a.flatten < 3) a.flatter = true;
                        if (b.flatten < 3) b.flatter = true;
                        ++split_why_[5];
                        continue;
                    }
                    if (a.depth >= o_.max_span_depth || b.depth >= o_.max_span_depth) {
                        std::ostringstream os;
                        const PairDesc& pa = m_.pairs[a.pair];
                        const PairDesc& pb = m_.pairs[b.pair];
                        os << "trim: on patch " << m_.patches[size_t(pw.patch)].name
                           << " the intersection curves with "
                           << m_.patches[size_t(pa.a == pw.patch ? pa.b : pa.a)].name
                           << " and with "
                           << m_.patches[size_t(pb.a == pw.patch ? pb.b : pb.a)].name
                           << " meet or come too close near "
                           << fmt_uv(pw.vertices[pw.quads[i].c0].uv)
                           << ": where three surfaces meet at a point the trimming cannot "
                              "separate the curves; move or resize one of the solids so that "
                              "their surfaces do not pass through one point";
                        meets.push_back(os.str());
                        continue;
                    }
                    a.split = b.split = true;
                    ++split_why_[5];
                }
            }
        }
        if (!meets.empty()) {
            std::sort(meets.begin(), meets.end());
            meets.erase(std::unique(meets.begin(), meets.end()), meets.end());
            for (auto& s : meets) fail(s);
            return false;
        }
        std::vector<SpanWork> next;
        for (SpanWork& s : spans_) {
            if (s.flatter && !s.split) {
                ++s.flatten;
                s.flatter = false;
                any_split = true;
            }
            if (!s.split) {
                next.push_back(s);
                continue;
            }
            any_split = true;
            if (s.depth >= o_.max_span_depth) {
                const PairDesc& pd = m_.pairs[s.pair];
                std::ostringstream os;
                os << "trim: no visibility triangles for the curve of "
                   << m_.patches[size_t(pd.a)].name << " with " << m_.patches[size_t(pd.b)].name
                   << " near parameter " << s.t0 << " after " << s.depth
                   << " halvings (the curve passes near a singular point of a parameterization, "
                      "such as a pole, turns sharply, or runs along a patch edge, so its tangent "
                      "cannot be enclosed); move the solids so that the curve keeps away from "
                      "poles and crosses patch edges at an angle";
                fail(os.str());
                return false;
            }
            SpanWork a = s, b = s;
            const double tm = 0.5 * s.t0 + 0.5 * s.t1;
            a.t1 = tm, b.t0 = tm;
            a.depth = b.depth = s.depth + 1;
            a.split = b.split = a.tangent_ok = b.tangent_ok = false;
            a.flatter = b.flatter = false;
            next.push_back(a);
            next.push_back(b);
        }
        spans_.swap(next);
        if (debugging())
            std::fprintf(stderr, "trim: round %d: %zu spans (overlaps %zu)\n", round, spans_.size(),
                         split_why_[5]);
        if (!any_split) {
            if (debugging())
                std::fprintf(stderr,
                             "trim: %zu spans; halvings: tangent %zu, chord %zu, slope %zu, apex "
                             "outside %zu, overlap %zu\n",
                             spans_.size(), split_why_[1], split_why_[2], split_why_[3],
                             split_why_[4], split_why_[5]);
            return true;
        }
    }
}

// Steps 3 to 5 for one patch with spans.
bool Trimmer::build_patch(PatchWork& pw, trim::TrimSet& ts) {
    const PatchDesc& d = m_.patches[size_t(pw.patch)];
    const int own = d.solid;
    // Boundary points: curve vertices on the edges, the corners, and on a
    // periodic seam each point at both ends.
    std::vector<PatchVertex> verts = pw.vertices;
    auto add = [&](const V2& uv, uint32_t cv) {
        for (uint32_t i = 0; i < verts.size(); ++i)
            if (verts[i].uv == uv) {
                // A curve through a domain corner: the corner is that curve
                // vertex (on a periodic seam, at both ends).
                if (verts[i].curve_vertex == trim::none) verts[i].curve_vertex = cv;
                return i;
            }
        verts.push_back({uv, cv});
        return uint32_t(verts.size() - 1);
    };
    for (const V2 c :
         {V2{d.lo[0], d.lo[1]}, V2{d.hi[0], d.lo[1]}, V2{d.lo[0], d.hi[1]}, V2{d.hi[0], d.hi[1]}})
        add(c, trim::none);
    for (size_t i = 0, n = verts.size(); i < n; ++i)
        for (int k = 0; k < 2; ++k) {
            if (!d.periodic[k]) continue;
            V2 uv = verts[i].uv;
            if (uv[k] == d.lo[k]) {
                uv[k] = d.hi[k];
                add(uv, verts[i].curve_vertex);
            } else if (uv[k] == d.hi[k]) {
                uv[k] = d.lo[k];
                add(uv, verts[i].curve_vertex);
            }
        }
    // Apices.
    std::vector<std::array<uint32_t, 2>> apex(pw.spans.size());
    for (size_t i = 0; i < pw.spans.size(); ++i) {
        apex[i][0] = add(pw.quads[i].left, trim::none);
        apex[i][1] = add(pw.quads[i].right, trim::none);
    }
    CDT cdt;
    std::vector<CDT::Vertex_handle> vh(verts.size());
    for (uint32_t i = 0; i < verts.size(); ++i) {
        vh[i] = cdt.insert(Pt(verts[i].uv[0], verts[i].uv[1]));
        vh[i]->info() = i;
    }
    if (cdt.number_of_vertices() != verts.size()) {
        fail("trim: patch " + d.name + ": two domain points coincide (a bake bug)");
        return false;
    }
    try {
        // The rectangle's edges through their boundary points.
        for (int k = 0; k < 2; ++k)
            for (const double fixed : {d.lo[k], d.hi[k]}) {
                std::vector<uint32_t> on;
                for (uint32_t i = 0; i < verts.size(); ++i)
                    if (verts[i].uv[size_t(k)] == fixed) on.push_back(i);
                std::sort(on.begin(), on.end(), [&](uint32_t a, uint32_t b) {
                    return verts[a].uv[size_t(1 - k)] < verts[b].uv[size_t(1 - k)];
                });
                for (size_t j = 1; j < on.size(); ++j)
                    cdt.insert_constraint(vh[on[j - 1]], vh[on[j]]);
            }
        for (size_t i = 0; i < pw.spans.size(); ++i) {
            const SideQuad& q = pw.quads[i];
            cdt.insert_constraint(vh[q.c0], vh[apex[i][0]]);
            cdt.insert_constraint(vh[apex[i][0]], vh[q.c1]);
            cdt.insert_constraint(vh[q.c1], vh[apex[i][1]]);
            cdt.insert_constraint(vh[apex[i][1]], vh[q.c0]);
        }
    } catch (const std::exception&) {
        fail("trim: patch " + d.name +
             ": the visibility triangles' edges cross each other or the domain's edge (a bake "
             "bug: they were checked apart)");
        return false;
    }
    if (cdt.number_of_vertices() != verts.size()) {
        fail("trim: patch " + d.name + ": constraint edges cross (a bake bug)");
        return false;
    }
    // Regions.
    for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
    int regions = 0;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        if (f->info() >= 0) continue;
        std::queue<CDT::Face_handle> todo;
        f->info() = regions;
        todo.push(f);
        while (!todo.empty()) {
            const CDT::Face_handle g = todo.front();
            todo.pop();
            for (int e = 0; e < 3; ++e) {
                const CDT::Face_handle h = g->neighbor(e);
                if (cdt.is_infinite(h) || h->info() >= 0 || cdt.is_constrained({g, e})) continue;
                h->info() = regions;
                todo.push(h);
            }
        }
        ++regions;
    }
    // Each span's quadrilateral region and the regions on its two sides.
    std::vector<int> quad_region(pw.spans.size()), side_region[2];
    side_region[0].assign(pw.spans.size(), -1);
    side_region[1].assign(pw.spans.size(), -1);
    std::vector<char> is_quad(size_t(regions), 0);
    for (size_t i = 0; i < pw.spans.size(); ++i) {
        const SideQuad& q = pw.quads[i];
        for (int s = 0; s < 2; ++s) {
            CDT::Face_handle f;
            int e = 0;
            if (!cdt.is_edge(vh[q.c0], vh[apex[i][size_t(s)]], f, e)) {
                fail("trim: patch " + d.name +
                     ": a visibility triangle's edge was split (a bake bug)");
                return false;
            }
            // The quadrilateral is on the side of c0 -> apex that the chord
            // is: the face whose third vertex is not across.
            const CDT::Face_handle g = f->neighbor(e);
            // f holds the edge's vertices at (e+1, e+2); its third vertex is f->vertex(e).
            const Pt a = vh[q.c0]->point(), b = vh[apex[i][size_t(s)]]->point();
            const Pt c1(pw.vertices[q.c1].uv[0], pw.vertices[q.c1].uv[1]);
            const CGAL::Orientation chord_side = CGAL::orientation(a, b, c1);
            const bool f_inside =
                !cdt.is_infinite(f) && CGAL::orientation(a, b, f->vertex(e)->point()) == chord_side;
            const CDT::Face_handle in = f_inside ? f : g, outf = f_inside ? g : f;
            quad_region[i] = in->info();
            is_quad[size_t(in->info())] = 1;
            side_region[s][i] = cdt.is_infinite(outf) ? -1 : outf->info();
        }
    }
    // Classification: memberships of each non-quadrilateral region.
    const size_t ns =
        m_.csg.empty() ? 0 : size_t(*std::max_element(solids_.begin(), solids_.end()) + 1);
    std::vector<std::vector<signed char>> member(size_t(regions), std::vector<signed char>(ns, -1));
    for (size_t i = 0; i < pw.spans.size(); ++i) {
        const SpanWork& s = spans_[pw.spans[i].first];
        const int side = pw.spans[i].second;
        const PairDesc& pd = m_.pairs[s.pair];
        const int other = side == 0 ? pd.b : pd.a;
        const int S = m_.patches[size_t(other)].solid;
        // The local test at the span's middle.
        const std::array<double, 4>& u = s.mid_u;
        std::array<double, 4> T{};
        if (!point_tangent(m_, s.pair, s.var, u, T)) {
            fail("trim: patch " + d.name + ": the curve's tangent is singular (a bake bug)");
            return false;
        }
        double Pu[3], Pv[3], Qu[3], Qv[3];
        const int os = 1 - side;
        m_.kernels.patch[size_t(pw.patch)].d1(u[size_t(2 * side)], u[size_t(2 * side + 1)], Pu, Pv);
        m_.kernels.patch[size_t(other)].d1(u[size_t(2 * os)], u[size_t(2 * os + 1)], Qu, Qv);
        // Left of the direction of increasing t, in P's domain.
        const double tx = T[size_t(2 * side)], ty = T[size_t(2 * side + 1)];
        const V3 left{-ty * Pu[0] + tx * Pv[0], -ty * Pu[1] + tx * Pv[1], -ty * Pu[2] + tx * Pv[2]};
        V3 nq = cross({Qu[0], Qu[1], Qu[2]}, {Qv[0], Qv[1], Qv[2]});
        if (m_.patches[size_t(other)].flip) nq = {-nq[0], -nq[1], -nq[2]};
        const double dd = dot(left, nq);
        if (!(std::fabs(dd) > 1e-9 * norm(left) * norm(nq))) {
            fail("trim: patch " + d.name + ": the surfaces meet tangentially near " +
                 fmt_uv(pw.vertices[pw.quads[i].c0].uv) +
                 ", so which side is inside cannot be told; move the solids apart or through");
            return false;
        }
        const bool left_inside = dd < 0;
        ++out_.stats.local_tests;
        for (int sd = 0; sd < 2; ++sd) {
            const int r = side_region[sd][i];
            if (r < 0) continue;
            // sd 0 is the left apex's side.
            const signed char v = (sd == 0) == left_inside ? 1 : 0;
            signed char& mm = member[size_t(r)][size_t(S)];
            if (mm >= 0 && mm != v) {
                fail("trim: patch " + d.name + ": the region near " +
                     fmt_uv(pw.vertices[pw.quads[i].c0].uv) + " is both inside and outside solid " +
                     std::to_string(S) +
                     " by its curves (curves that meet: three solids at a point); move one "
                     "solid");
                return false;
            }
            mm = v;
        }
    }
    // Global tests where no curve decided, at the centroid of the region's
    // largest face.
    std::vector<double> best_area(static_cast<size_t>(regions), -1.0);
    std::vector<V2> probe(static_cast<size_t>(regions));
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        const Pt a = f->vertex(0)->point(), b = f->vertex(1)->point(), c = f->vertex(2)->point();
        const double area =
            0.5 * std::fabs((b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y()));
        if (area > best_area[size_t(f->info())])
            best_area[size_t(f->info())] = area,
            probe[size_t(f->info())] = {(a.x() + b.x() + c.x()) / 3, (a.y() + b.y() + c.y()) / 3};
    }
    std::vector<char> keep(size_t(regions), 0), flip(size_t(regions), 0);
    for (int r = 0; r < regions; ++r) {
        if (is_quad[size_t(r)]) continue;
        for (int S : solids_) {
            if (S == own || member[size_t(r)][size_t(S)] >= 0) continue;
            double P[3];
            m_.kernels.patch_eval(pw.patch, probe[size_t(r)][0], probe[size_t(r)][1], P);
            bool ok = true;
            const bool in = inside_solid(S, {P[0], P[1], P[2]}, d.name, probe[size_t(r)], ok);
            if (!ok) return false;
            member[size_t(r)][size_t(S)] = in ? 1 : 0;
        }
        const int root = m_.roots[size_t(object_)];
        const bool in = csg_eval(root, own, true, member[size_t(r)]);
        const bool outv = csg_eval(root, own, false, member[size_t(r)]);
        keep[size_t(r)] = in != outv;
        flip[size_t(r)] = outv;
        if (debugging()) {
            std::fprintf(stderr, "trim: patch %s region %d at (%g, %g): keep %d flip %d, in",
                         d.name.c_str(), r, probe[size_t(r)][0], probe[size_t(r)][1],
                         int(keep[size_t(r)]), int(flip[size_t(r)]));
            for (int S : solids_)
                std::fprintf(stderr, " %d:%d", S, int(member[size_t(r)][size_t(S)]));
            std::fprintf(stderr, "\n");
        }
    }
    // Output.
    trim::PatchTrim pt;
    pt.patch = uint32_t(pw.patch);
    pt.state = trim::State::trimmed;
    pt.first_vertex = uint32_t(ts.vertices.size());
    pt.first_triangle = uint32_t(ts.triangles.size());
    std::vector<uint32_t> out_index(verts.size(), trim::none);
    auto vid = [&](uint32_t v) {
        if (out_index[v] == trim::none) {
            out_index[v] = uint32_t(ts.vertices.size()) - pt.first_vertex;
            ts.vertices.push_back({verts[v].uv, verts[v].curve_vertex});
        }
        return out_index[v];
    };
    auto simple = [&](uint32_t a, uint32_t b, uint32_t c, bool fl) {
        trim::Triangle t;
        t.v = {vid(a), vid(b), vid(c)};
        t.flip = fl;
        ts.triangles.push_back(t);
        ++out_.stats.simple_triangles;
    };
    bool any_kept = false, any_dropped = false;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        const int r = f->info();
        if (is_quad[size_t(r)]) continue;
        if (!keep[size_t(r)]) {
            any_dropped = true;
            continue;
        }
        any_kept = true;
        simple(f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info(), flip[size_t(r)]);
    }
    for (size_t i = 0; i < pw.spans.size(); ++i) {
        const int rl = side_region[0][i], rr = side_region[1][i];
        const bool kl = rl >= 0 && keep[size_t(rl)], kr = rr >= 0 && keep[size_t(rr)];
        const SideQuad& q = pw.quads[i];
        if (kl && kr) {
            if (flip[size_t(rl)] != flip[size_t(rr)]) {
                fail("trim: patch " + d.name + ": kept on both sides of a curve near " +
                     fmt_uv(pw.vertices[q.c0].uv) +
                     " with opposite orientations; this CSG tree is not supported");
                return false;
            }
            simple(q.c0, q.c1, apex[i][0], flip[size_t(rl)]);
            simple(q.c1, q.c0, apex[i][1], flip[size_t(rl)]);
            continue;
        }
        if (!kl && !kr) continue;
        const uint32_t si = pw.spans[i].first;
        auto span_index = [&]() {
            // Spans are stored once, shared by both patches.
            auto it = span_out_.find(si);
            if (it != span_out_.end()) return it->second;
            const SpanWork& s = spans_[si];
            trim::Span sp;
            sp.region = s.region, sp.t0 = s.t0, sp.t1 = s.t1;
            sp.v0 = cv_of_.at({s.region, s.t0}), sp.v1 = cv_of_.at({s.region, s.t1});
            const uint32_t k = uint32_t(ts.spans.size());
            ts.spans.push_back(sp);
            span_out_[si] = k;
            return k;
        };
        trim::Triangle t;
        t.span = span_index();
        t.side = uint8_t(pw.spans[i].second);
        if (kl) {
            t.v = {vid(apex[i][0]), vid(q.c0), vid(q.c1)};
            t.forward = true;
            t.flip = flip[size_t(rl)];
        } else {
            t.v = {vid(apex[i][1]), vid(q.c1), vid(q.c0)};
            t.forward = false;
            t.flip = flip[size_t(rr)];
        }
        ts.triangles.push_back(t);
        ++out_.stats.curve_triangles;
        any_kept = true;
    }
    pt.vertex_count = uint32_t(ts.vertices.size()) - pt.first_vertex;
    pt.triangle_count = uint32_t(ts.triangles.size()) - pt.first_triangle;
    (void)any_dropped;
    if (!any_kept) {
        // Nothing of it is kept: dropped, its triangles taken back.
        ts.vertices.resize(pt.first_vertex);
        ts.triangles.resize(pt.first_triangle);
        pt.state = trim::State::dropped;
        pt.vertex_count = pt.triangle_count = 0;
    }
    ts.patches.push_back(pt);
    return true;
}

TrimResult Trimmer::run() {
    const auto t0 = Clock::now();
    if (object_ < 0 || object_ >= int(m_.roots.size()) || m_.roots[size_t(object_)] < 0) {
        fail("trim: the module has no CSG tree for this object (generated code too old: "
             "regenerate it)");
        return out_;
    }
    collect_solids(m_.roots[size_t(object_)]);
    std::sort(solids_.begin(), solids_.end());
    solids_.erase(std::unique(solids_.begin(), solids_.end()), solids_.end());
    // Classification needs every solid's normals outward.
    for (int S : solids_) {
        const double v = solid_volume(m_, S);
        if (!(v > 0)) {
            std::string name = "?";
            for (const PatchDesc& d : m_.patches)
                if (d.solid == S) {
                    name = d.name;
                    break;
                }
            std::ostringstream os;
            os << "trim: the solid of patch " << name << " has volume " << v
               << " by its own normals: they point inward (a profile drawn clockwise), or it "
                  "does not close; draw the profile counter-clockwise, or pass it through "
                  "reverse_profile, or flip the solid";
            fail(os.str());
            return out_;
        }
    }
    for (uint32_t c = 0; c < cs_.curves.size(); ++c)
        for (uint32_t r = 0; r < cs_.curves[c].region_count; ++r) {
            if (curve_of_.size() <= cs_.curves[c].first_region + r)
                curve_of_.resize(cs_.curves[c].first_region + r + 1, trim::none);
            curve_of_[cs_.curves[c].first_region + r] = c;
        }
    if (!build_spans()) return out_;
    trim::TrimSet ts;
    // Every patch of the object's solids, in patch order.
    std::vector<int> patches;
    for (int p = 0; p < int(m_.patches.size()); ++p)
        if (std::binary_search(solids_.begin(), solids_.end(), m_.patches[size_t(p)].solid))
            patches.push_back(p);
    for (int p : patches) {
        const int w = work_of_[size_t(p)];
        if (w >= 0) {
            if (!build_patch(patches_[size_t(w)], ts)) return out_;
            continue;
        }
        // No curve: one region, the whole rectangle, classified globally.
        const PatchDesc& d = m_.patches[size_t(p)];
        std::vector<signed char> member(solids_.empty() ? 0 : size_t(solids_.back() + 1), -1);
        if (!m_.kernels.patch[size_t(p)].eval) {
            fail("trim: patch " + d.name + " has no kernels in the bake program (a bake bug)");
            return out_;
        }
        double P[3];
        m_.kernels.patch_eval(p, 0.5 * d.lo[0] + 0.5 * d.hi[0], 0.5 * d.lo[1] + 0.5 * d.hi[1], P);
        for (int S : solids_) {
            if (S == d.solid) continue;
            bool ok = true;
            const bool inS =
                inside_solid(S, {P[0], P[1], P[2]}, d.name,
                             {0.5 * d.lo[0] + 0.5 * d.hi[0], 0.5 * d.lo[1] + 0.5 * d.hi[1]}, ok);
            if (!ok) return out_;
            member[size_t(S)] = inS ? 1 : 0;
        }
        const int root = m_.roots[size_t(object_)];
        const bool in = csg_eval(root, d.solid, true, member);
        const bool outv = csg_eval(root, d.solid, false, member);
        trim::PatchTrim pt;
        pt.patch = uint32_t(p);
        pt.state = in != outv ? trim::State::whole : trim::State::dropped;
        pt.flip = in != outv && outv;
        pt.first_vertex = uint32_t(ts.vertices.size());
        pt.first_triangle = uint32_t(ts.triangles.size());
        ts.patches.push_back(pt);
    }
    // Curve vertices: only those the stored vertices and spans use.
    std::vector<uint32_t> used(cvs_.size(), trim::none);
    auto remap = [&](uint32_t& v) {
        if (v == trim::none) return;
        if (used[v] == trim::none) {
            used[v] = uint32_t(ts.curve_vertices.size());
            ts.curve_vertices.push_back(cvs_[v]);
        }
        v = used[v];
    };
    for (trim::Vertex& v : ts.vertices) remap(v.curve_vertex);
    for (trim::Span& s : ts.spans) remap(s.v0), remap(s.v1);
    for (const trim::PatchTrim& pt : ts.patches) {
        ++out_.stats.patches;
        out_.stats.whole += pt.state == trim::State::whole;
        out_.stats.dropped += pt.state == trim::State::dropped;
        out_.stats.trimmed += pt.state == trim::State::trimmed;
    }
    out_.stats.spans = ts.spans.size();
    out_.stats.seconds = seconds_since(t0);
    out_.trim = std::move(ts);
    return out_;
}

} // namespace

TrimResult trim_object(const Module& module, int object, const curve::CurveSet& curves,
                       const TrimOptions& options) {
    Trimmer t(module, object, curves, options);
    return t.run();
}

} // namespace shapes::bake
