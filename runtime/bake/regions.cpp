// Stages 4 and 5 of the bake: a piece's arcs cut into runs of one regular
// variable (parameterization regions), and the runs covered by convergence
// regions proven by the interval Kantorovich test (the step is step_impl;
// RegionBaker drives it).
#include "internal.hpp"
#include <limits>

namespace shapes::bake {

using namespace detail;

// One step of the proof (appendix B, eq. 18-23), for G = C F with C the
// midpoint inverse of A = D_{-u_var}F over [I] x D: Newton on G is Newton on
// F step for step, and G's constants are those of a well-conditioned system
// (||DG^-1|| about 1), so the bound is not inflated by ||A^-1||^2. In the
// infinity norm, for every c in I and x0 in D (for a chained step: the
// chain's iterate x0 = x_k(c)):
//   F(c, x0) in Fv, the interval value, cut to [-F_bound, F_bound] when
//   chained (F_bound: the previous step's F_next),
//   ||G(c, x0)|| <= Fn = ||C Fv||, ||DG^-1|| <= beta = 1 / (1 - ||E||), E = I - C A,
//   the step h = DG^-1 G in G + E [-rho0, rho0], rho0 = beta Fn,
//   image = D - h (every Newton image), P0 = image + [-rho, rho] (eq. 20),
//   M = max_i sum_{j,l dependent} |(C d2F)_ijl| over [I] x P0 (eq. 22),
//   K = Fn beta^2 M (eq. 23),
//   F_next_i = 1/2 MF_i rho^2 >= |F_i(c, x1)|, MF_i = sum_{j,l} |d2F_ijl|
//   over P0 (Taylor about x0, where F + A h = 0).
// The run time's step is the double one: F off by up to delta = kSlackF,
// the solve by eta (relative error gamma = kSlackSolve cond(A)), and x1
// rounded (xi, at most tau); rho, the image and F_next allow for all three:
//   F(x1~) = -delta - A eta + A xi + R, |R_i| <= 1/2 MF_i |x1~ - x0|^2.
namespace {
// x times fscale (a power of two): exact unless the product is subnormal,
// and then the lower bound rounds down (FE_UPWARD is in force).
Interval scale_outward(Interval x, double fscale) {
    return Interval(-((-x.lo) * fscale), x.hi * fscale);
}
} // namespace

KantorovichStep step_impl(const Kernels& kernels, int pair, int var, Interval I,
                          const std::array<Interval, 3>& D, double fscale,
                          const std::array<double, 3>* F_bound) {
    KantorovichStep out;
    auto box = [&](const Vec3& d) {
        std::array<Interval, 4> b;
        b[var] = I;
        for (int i = 0, n = 0; i < 4; ++i)
            if (i != var) b[i] = d[n++];
        return b;
    };
    auto scaled = [&](Interval x) { return scale_outward(x, fscale); };
    Interval Fv[3], J[3][4], Fu[3];
    kernels.pair_FJ_iv(pair, box(D).data(), Fv, J);
    // F over [I] x D also in mean value form, F(m) + J ([I] x D - m): second
    // order in the box's width where the natural value is first order with
    // the Bernstein forms' large constant; both enclose F there.
    Interval Fmv[3];
    {
        const std::array<Interval, 4> b = box(D);
        std::array<Interval, 4> m;
        for (int j = 0; j < 4; ++j) m[j] = Interval(mid(b[j]));
        kernels.pair_F_iv(pair, m.data(), Fmv);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 4; ++j) Fmv[i] += J[i][j] * (b[j] - m[j]);
    }
    for (int i = 0; i < 3; ++i) {
        const Interval t = intersect(Fv[i], Fmv[i]);
        if (!is_nan(Fmv[i]) && !is_nan(t)) Fv[i] = t;
        Fv[i] = Fu[i] = scaled(Fv[i]);
        if (F_bound && !is_nan(Fv[i])) {
            const Interval cut = intersect(Fv[i], Interval(-(*F_bound)[i], (*F_bound)[i]));
            if (!is_nan(cut)) Fv[i] = cut;
        }
        for (int j = 0; j < 4; ++j) J[i][j] = scaled(J[i][j]);
    }
    // The proof runs in the equilibrated variables y = x / s (s_n powers of
    // two from column_scales, so every conversion is exact): A S, the second
    // derivatives times s_j s_l, D / s; the norms below are those of y. The
    // run time's iterates in x are s times those of Newton on the y system
    // bit for bit (Cramer's rule commutes with scaling a column by a power
    // of two), so its slack terms carry over. Without it, one long column
    // (a hub's angle beside a thin tube's) inflates ||E|| and K in the
    // infinity norm of x, and boxes that stage 2 accepts in the scaled
    // norm (regularity_scaled) could not be proven.
    const std::array<double, 3> s = column_scales(drop_column(J, var));
    out.scale = s;
    int dep[3];
    for (int j = 0, n = 0; j < 4; ++j)
        if (j != var) dep[n++] = j;
    for (int i = 0; i < 3; ++i)
        for (int n = 0; n < 3; ++n) J[i][dep[n]] = J[i][dep[n]] * Interval(s[n]);
    std::array<Interval, 3> Dy;
    for (int n = 0; n < 3; ++n) Dy[n] = D[n] * Interval(1.0 / s[n]);
    auto to_x = [&](const Vec3& y) {
        Vec3 x;
        for (int n = 0; n < 3; ++n) x[n] = y[n] * Interval(s[n]);
        return x;
    };
    const Mat3 A = drop_column(J, var);
    const Regularity R = regularity(A);
    if (!R.regular) return out;
    out.regular = true;
    out.C = R.C;
    const Vec3 Gv = mul(R.C, Vec3{Fv[0], Fv[1], Fv[2]});
    out.Fn = norm_inf(Gv);
    out.beta = 1.0 / -(R.e - 1.0); // 1 / (1 - ||E||), rounded up
    const double normC = norm_inf(R.C), normA = norm_inf(A);
    const double epsC = normC * kSlackF;
    const double gamma = kSlackSolve * normA * out.beta * normC; // kSlackSolve cond(A)
    const double rho0 = out.beta * (out.Fn + epsC);
    double dmag = 0;
    for (const Interval& d : Dy) dmag = std::fmax(dmag, mag(d));
    const double tau = 0x1p-52 * (dmag + rho0 + rho0);
    const double rho = rho0 + gamma * rho0;
    auto unbounded = [&] {
        out.K = INFINITY;
        out.F_next = {INFINITY, INFINITY, INFINITY};
        for (int j = 0; j < 3; ++j) out.image[j] = out.P0[j] = Interval(-INFINITY, INFINITY);
        out.M = INFINITY;
        return out;
    };
    // Regular, but no bound on the step: nothing is claimed.
    if (!std::isfinite(rho + tau) || !(gamma < 0.5)) return unbounded();
    const Interval r0(-rho0, rho0), eps(-epsC, epsC), slack(-(gamma * rho0), gamma * rho0),
        t(-tau, tau), r(-(rho + tau), rho + tau);
    const Vec3 Er = mul(R.E, Vec3{r0, r0, r0});
    out.image_slack = -((-epsC) - gamma * rho0 - tau); // rounded down
    for (int j = 0; j < 3; ++j) {
        out.image[j] = Dy[j] - (Gv[j] + eps + Er[j] + slack) + t;
        out.P0[j] = out.image[j] + r;
    }
    if (!finite(out.P0[0]) || !finite(out.P0[1]) || !finite(out.P0[2])) return unbounded();
    Interval H[3][4][4];
    kernels.pair_D2_iv(pair, box(to_x(out.P0)).data(), H);
    for (int i = 0; i < 3; ++i)
        for (int n = 0; n < 3; ++n)
            for (int q = 0; q < 3; ++q)
                H[i][dep[n]][dep[q]] = H[i][dep[n]][dep[q]] * Interval(s[n] * s[q]);
    double M = 0;
    std::array<double, 3> MF{};
    for (int i = 0; i < 3; ++i) {
        double row = 0;
        for (int j = 0; j < 4; ++j)
            for (int l = 0; l < 4; ++l) {
                if (j == var || l == var) continue;
                const Interval CH = Interval(R.C[i][0]) * scaled(H[0][j][l]) +
                                    Interval(R.C[i][1]) * scaled(H[1][j][l]) +
                                    Interval(R.C[i][2]) * scaled(H[2][j][l]);
                row += mag(CH);
                MF[i] += mag(scaled(H[i][j][l]));
            }
        if (!(row <= M)) M = row;
    }
    out.M = M;
    out.K = (out.Fn + epsC) * out.beta * out.beta * M;
    if (!std::isfinite(out.K)) out.K = INFINITY;
    // The image again in the mean value form of the Newton map N(x) = x -
    // A^-1 F over D: N(D) in N(m) + [-L r, L r], m = mid D, r = |D - m|, with
    // N_x v = A^-1 d2F[v, h] and so |N_x| <= L = beta M |h|, |h| bounded by
    // the uncut F over D. Far from the curve D - h (above) grows by the
    // width of h at every step, so that a start point far from part of its
    // region could only be proven over tiny pieces; this form shrinks by
    // about K per step and keeps N(m), taken at a point, as narrow as the
    // curve's own motion over I. Both hold every image; P0 follows the
    // intersection (M and MF, over the larger P0, still bound it).
    bool thick = false;
    for (const Interval& d : Dy) thick |= d.lo < d.hi;
    if (thick && std::isfinite(M)) {
        Vec3 m;
        double rad = 0;
        for (int j = 0; j < 3; ++j) {
            m[j] = Interval(mid(Dy[j]));
            rad = std::fmax(rad, mag(Dy[j] - m[j]));
        }
        Interval Fm[3], Jm[3][4];
        kernels.pair_FJ_iv(pair, box(to_x(m)).data(), Fm, Jm);
        for (int i = 0; i < 3; ++i) {
            Fm[i] = scaled(Fm[i]);
            for (int j = 0; j < 4; ++j) Jm[i][j] = scaled(Jm[i][j]);
            for (int n = 0; n < 3; ++n) Jm[i][dep[n]] = Jm[i][dep[n]] * Interval(s[n]);
        }
        const Regularity Rm = regularity(drop_column(Jm, var));
        const double L = out.beta * M * (out.beta * norm_inf(mul(R.C, Vec3{Fu[0], Fu[1], Fu[2]})));
        if (Rm.regular && std::isfinite(L)) {
            const Vec3 Gm = mul(Rm.C, Vec3{Fm[0], Fm[1], Fm[2]});
            const double rho_m = (1.0 / -(Rm.e - 1.0)) * norm_inf(Gm);
            const Interval rm(-rho_m, rho_m);
            const Vec3 Erm = mul(Rm.E, Vec3{rm, rm, rm});
            // The run time's double step: A^-1 delta, the solve, the rounding.
            const double w = L * rad + out.beta * epsC + gamma * rho0 + tau;
            Vec3 img;
            bool ok = std::isfinite(w);
            for (int j = 0; j < 3 && ok; ++j) {
                img[j] = intersect(out.image[j], m[j] - (Gm[j] + Erm[j]) + Interval(-w, w));
                ok = !is_nan(img[j]);
            }
            if (ok)
                for (int j = 0; j < 3; ++j) {
                    out.image[j] = img[j];
                    out.P0[j] = img[j] + r;
                }
        }
    }
    const double step = rho + tau;
    for (int i = 0; i < 3; ++i) {
        const double arow = mag(A[i][0]) + mag(A[i][1]) + mag(A[i][2]);
        out.F_next[i] = 0.5 * MF[i] * step * step + kSlackF + arow * (gamma * rho0 + tau);
        if (!std::isfinite(out.F_next[i])) out.F_next[i] = INFINITY;
    }
    out.image = to_x(out.image);
    out.P0 = to_x(out.P0);
    return out;
}

// The first step's inputs for a sloped start x0(c) = s + g (c - m) in the
// run time's double arithmetic (curve::start_at), m = 0.5 m_lo + 0.5 m_hi
// rounded to nearest (in the interval cm). D0 = s + g (I - cm) holds every
// such x0(c): each rounding is monotone. |F(c, x0(c))| is bounded piece by
// piece over I (eight pieces: the boxes of a piece's segment are small, so
// that J_p + J_dep g over them is not inflated by the variables'
// decorrelation, as when two coaxial revolutions' angles turn F's Cartesian
// components together only along the line): on piece [c0, c1] with middle
// c_k, by the mean value form about the exact line's point (c_k, s + g (c_k
// - m)), F(c, x0(c)) lies in F(c_k, line_k) + (J_p + J_dep g)(B_k) (c - c_k)
// + J_dep(B_k) 2 delta, B_k = [c0, c1] x (s + g ([c0, c1] - cm) + delta),
// with delta the rounding of x0(c) off the exact line (below 2^-51 (|s| + 2
// |g| |c - m|) per component, for three roundings or a fused multiply-add).
// Near the curve J_p + J_dep g is about 0 (g is its tangent), so the bound
// is second order in the pieces' width where F over [I] x D0 is first order.
SlopedStart sloped_start_impl(const Kernels& kernels, int pair, int var, Interval I, double m_lo,
                              double m_hi, const std::array<double, 3>& s,
                              const std::array<double, 3>& g, double fscale) {
    SlopedStart out;
    auto scaled = [&](Interval x) { return scale_outward(x, fscale); };
    auto box_of = [&](Interval c, const Vec3& dep) {
        std::array<Interval, 4> b;
        b[var] = c;
        for (int i = 0, n = 0; i < 4; ++i)
            if (i != var) b[i] = dep[n++];
        return b;
    };
    const Interval cm = Interval(0.5 * m_lo) + Interval(0.5 * m_hi);
    const Interval t = I - cm;
    for (int n = 0; n < 3; ++n) out.D0[n] = Interval(s[n]) + Interval(g[n]) * t;
    if (!finite(out.D0[0]) || !finite(out.D0[1]) || !finite(out.D0[2])) return out;
    int dep[3];
    for (int j = 0, n = 0; j < 4; ++j)
        if (j != var) dep[n++] = j;
    Interval delta[3];
    for (int n = 0; n < 3; ++n) {
        const double e = 0x1p-51 * (std::fabs(s[n]) + 2 * std::fabs(g[n]) * mag(t));
        delta[n] = Interval(-e, e);
    }
    constexpr int pieces = 8;
    const double lo = I.lo, hi = I.hi;
    for (int q = 0; q < pieces; ++q) {
        const double c0 = q == 0 ? lo : lo + (hi - lo) * (double(q) / pieces);
        const double c1 = q == pieces - 1 ? hi : lo + (hi - lo) * (double(q + 1) / pieces);
        if (!(c0 <= c1)) return out;
        const Interval Ik(c0, c1);
        const Interval ck(mid(Ik));
        Vec3 line_k, seg;
        for (int n = 0; n < 3; ++n) {
            line_k[n] = Interval(s[n]) + Interval(g[n]) * (ck - cm) + delta[n];
            seg[n] = Interval(s[n]) + Interval(g[n]) * (Ik - cm) + delta[n];
        }
        Interval Fk[3], Jk[3][4], FB[3];
        kernels.pair_F_iv(pair, box_of(ck, line_k).data(), Fk);
        kernels.pair_FJ_iv(pair, box_of(Ik, seg).data(), FB, Jk);
        for (int i = 0; i < 3; ++i) {
            Interval dir = scaled(Jk[i][var]);
            for (int n = 0; n < 3; ++n) dir += scaled(Jk[i][dep[n]]) * Interval(g[n]);
            Interval Fl = scaled(Fk[i]) + dir * (Ik - ck);
            for (int n = 0; n < 3; ++n) Fl += scaled(Jk[i][dep[n]]) * (delta[n] + delta[n]);
            out.F_bound[i] = std::fmax(out.F_bound[i], mag(Fl));
            if (!std::isfinite(out.F_bound[i])) return out;
        }
    }
    out.ok = true;
    return out;
}

SlopedStart sloped_start(const Kernels& kernels, int pair, int var, Interval I, double m_lo,
                         double m_hi, const std::array<double, 3>& s,
                         const std::array<double, 3>& g, double fscale) {
    RoundingGuard rounding;
    return sloped_start_impl(kernels, pair, var, I, m_lo, m_hi, s, g, fscale);
}

KantorovichStep kantorovich_step(const Kernels& kernels, int pair, int var, Interval I,
                                 const std::array<Interval, 3>& D, double fscale,
                                 const std::array<double, 3>& F_bound) {
    RoundingGuard rounding;
    return step_impl(kernels, pair, var, I, D, fscale, &F_bound);
}

KantorovichStep kantorovich_step(const Kernels& kernels, int pair, int var, Interval I,
                                 const std::array<Interval, 3>& D, double fscale) {
    RoundingGuard rounding;
    return step_impl(kernels, pair, var, I, D, fscale, nullptr);
}

KantorovichStep kantorovich_step(const Kernels& kernels, int pair, int var, Interval I,
                                 const KantorovichStep& prev, double fscale) {
    RoundingGuard rounding;
    return step_impl(kernels, pair, var, I, prev.image, fscale, &prev.F_next);
}

namespace detail {

std::array<double, 3> RegionBaker::start_point(const Run& run, double c) {
    const int p = run.var;
    // The arc holding c; a linear guess between its crossings, then Newton.
    size_t best = 0;
    double best_d = INFINITY;
    for (size_t i = 0; i < run.boxes.size(); ++i) {
        const auto [a, b] = run.range[i];
        const double d = c < a ? a - c : c > b ? c - b : 0.0;
        if (d < best_d) best_d = d, best = i;
    }
    const Box& bx = boxes_[run.boxes[best]].box;
    double u[4];
    for (int i = 0; i < 4; ++i) u[i] = mid(bx[i]);
    // From the centre of the box's curve at u_p = c (Krawczyk's operator
    // shrinks the box to it), not of the box: a box much wider than its
    // curve puts its centre nearer another root (a second circle of the pair).
    if (contains(bx[p], c)) {
        const Contracted X = contract(p, Interval(c), bx, 2);
        if (!X.empty)
            for (int i = 0, n = 0; i < 4; ++i)
                if (i != p) u[i] = mid(X.X[n++]);
    }
    u[p] = c;
    for (int it = 0; it < 12; ++it) {
        double F[3], J[3][4];
        pb_.FJ_point(u, F, J);
        NearestScope nearest;
        int dep[3], n = 0;
        for (int i = 0; i < 4; ++i)
            if (i != p) dep[n++] = i;
        double h0, h1, h2;
        curve::cramer3(J[0][dep[0]], J[0][dep[1]], J[0][dep[2]], J[1][dep[0]], J[1][dep[1]],
                       J[1][dep[2]], J[2][dep[0]], J[2][dep[1]], J[2][dep[2]], F[0], F[1], F[2], h0,
                       h1, h2);
        if (!std::isfinite(h0 + h1 + h2)) break;
        u[dep[0]] -= h0;
        u[dep[1]] -= h1;
        u[dep[2]] -= h2;
        if (std::fabs(h0) + std::fabs(h1) + std::fabs(h2) < 1e-15) break;
    }
    // A periodic variable may have stepped across its seam: take the copy
    // of the point next to the run's box, where the proofs look for it.
    for (int i = 0; i < 4; ++i) {
        if (i == p || !pb_.periodic(i)) continue;
        const double period = pb_.domain()[i].hi - pb_.domain()[i].lo;
        const double guess = mid(bx[i]);
        if (!(period > 0) || !std::isfinite(u[i])) continue;
        u[i] -= period * std::round((u[i] - guess) / period); // round: not the rounding mode
    }
    std::array<double, 3> s;
    for (int i = 0, n = 0; i < 4; ++i)
        if (i != p) s[n++] = u[i];
    return s;
}

// The curve's tangent at (c, s) as the start's slope: g = -A^-1 F_p, A =
// D_{-u_p}F, in round to nearest, rounded to binary32 (what the .shobj
// stores; the proof uses the stored value). Zero where it is not finite.
std::array<double, 3> RegionBaker::tangent_slope(const Run& run, double c,
                                                 const std::array<double, 3>& s) const {
    const int p = run.var;
    int dep[3];
    double u[4];
    u[p] = c;
    for (int i = 0, n = 0; i < 4; ++i)
        if (i != p) {
            dep[n] = i;
            u[i] = s[n++];
        }
    double F[3], J[3][4];
    pb_.FJ_point(u, F, J);
    NearestScope nearest;
    double h[3];
    curve::cramer3(J[0][dep[0]], J[0][dep[1]], J[0][dep[2]], J[1][dep[0]], J[1][dep[1]],
                   J[1][dep[2]], J[2][dep[0]], J[2][dep[1]], J[2][dep[2]], J[0][p], J[1][p],
                   J[2][p], h[0], h[1], h[2]);
    std::array<double, 3> g{};
    for (int n = 0; n < 3; ++n) {
        const double v = -h[n];
        if (!std::isfinite(v) || std::fabs(v) > double(std::numeric_limits<float>::max()))
            return {0, 0, 0};
        g[n] = double(static_cast<float>(v));
        if (g[n] == 0) g[n] = 0; // not -0: a zero slope is stored as none
    }
    return g;
}

namespace {
// The run time's region middle, 0.5 lo + 0.5 hi, in round to nearest.
[[gnu::noinline]] double middle_nearest(double lo, double hi) {
    NearestScope nearest;
    return 0.5 * lo + 0.5 * hi;
}
// The largest binary32 value not above b, when it is above a; else b.
double float_below(double a, double b) {
    float f = static_cast<float>(b);
    if (double(f) > b) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
    return double(f) > a ? double(f) : b;
}
} // namespace

// G: every curve point with u_p in I. Each of the run's boxes whose arc
// can reach I is contracted on its own (each is regular, their hull need
// not be) by Krawczyk's operator, which keeps every root of the box it is
// applied to; G is the hull of what remains.

bool RegionBaker::enclose_curve(const Run& run, Interval I, Vec3& G, int max_steps) {
    const int p = run.var;
    bool any = false;
    for (size_t i = 0; i < run.boxes.size(); ++i) {
        const auto [a, b] = run.range[i];
        if (b < I.lo || a > I.hi) continue;
        const Box& bx = boxes_[run.boxes[i]].box;
        const Interval Ib = intersect(I, bx[p]);
        if (is_nan(Ib)) continue;
        // Each box is contracted over its own u_p range once, not once per
        // proof: that X holds the box's curve for every I. A box only partly
        // in I is contracted again over Ib, from that X (it holds every root
        // of the box with u_p in Ib), which takes few steps.
        Contracted& all = contracted_[run.boxes[i]];
        if (!all.done) all = contract(p, bx[p], bx);
        if (all.empty) continue;
        const bool whole = Ib.lo == bx[p].lo && Ib.hi == bx[p].hi;
        const Contracted c = whole ? all : contract(p, Ib, box_of(p, Ib, all.X), max_steps);
        if (c.empty) continue;
        if (!any)
            G = c.X;
        else
            for (int j = 0; j < 3; ++j) G[j] = hull(G[j], c.X[j]);
        any = true;
    }
    if (!any && debugging()) std::fprintf(stderr, "bake: enclose: no box holds the curve\n");
    return any;
}

// The interval Kantorovich test over Newton images (paper section 4.2 and
// appendix B, eq. 18-23), in the infinity norm, G = C F: for every c in
// [lo, hi] and the k-th Newton iterate x_k(c) from the start point s (D_0 =
// s, D_k = the previous step's image), with A = D_{-u_p}F(c, x_k):
//   ||G|| <= Fn, ||(C A)^-1|| <= beta (regularity), P0 holds the step,
//   M = max_i sum_{j,l dependent} |d2G_i/du_j du_l| over P0,
//   K = Fn beta^2 M < 1/2  => Newton from x_k converges to the unique root
//   in the ball about x_k+1, inside P0.
// Fn is the interval value only at k = 0 (over the point s, where it is
// tight); later it is the Taylor bound 1/2 M |h|^2 of the step before
// (kantorovich_step's chained form), whenever that is smaller. The interval
// value over a box of iterates would be first order in the box's width,
// which is the curve's motion over [lo, hi]: the chain would then only prove
// narrow intervals, and a region would need thousands of proofs.
// Uniqueness against the curve: D_{-u_p}F regular over hull(P0, G).
bool RegionBaker::prove(const Run& run, double lo, double hi, const Start& st) {
    ++proofs_;
    const std::array<double, 3>& s = st.s;
    const int p = run.var;
    const Interval I(lo, hi);
    Vec3 D0{Interval(s[0]), Interval(s[1]), Interval(s[2])};
    // A sloped start (curve::start_at): D0 holds every x0(c), and Fb bounds
    // |F(c, x0(c))| (sloped_start, beside kantorovich_step).
    std::array<double, 3> Fb{};
    const bool sloped = st.sloped();
    if (sloped) {
        const SlopedStart ss =
            sloped_start_impl(pb_.kernels(), pb_.pair(), p, I, st.lo, st.hi, s, st.g, pb_.fscale());
        if (!ss.ok) return false;
        D0 = ss.D0;
        Fb = ss.F_bound;
    }
    double K_prev = INFINITY;
    std::optional<Vec3> G;
    int G_steps = 0;
    KantorovichStep step;
    // The tests that the Newton limit (in P0) is the curve point g(c), the
    // cheapest first.
    auto in_run_boxes = [&](const Vec3& P0) {
        // P0 inside the run's boxes: for c in I the curve point g(c) lies in
        // the box whose u_p range (its arc's) holds c, and D_{-u_p}F is
        // regular over that box (its mask), so F(c, .) has at most one root
        // in it: when P0 lies in every such box, the Newton limit in P0 is
        // g(c). No kernel is evaluated, and no enclosure of the curve needs
        // to be tight.
        bool any = false, inside = true;
        for (size_t i = 0; i < run.boxes.size() && inside; ++i) {
            const auto [a, b] = run.range[i];
            if (b < I.lo || a > I.hi) continue;
            any = true;
            const Box& bx = boxes_[run.boxes[i]].box;
            for (int j = 0, n = 0; j < 4; ++j)
                if (j != p) {
                    inside &= P0[n].lo >= bx[j].lo && P0[n].hi <= bx[j].hi;
                    ++n;
                }
        }
        return any && inside;
    };
    auto unique = [&](const KantorovichStep& step, const Vec3& D_prev, const Vec3& G) {
        const double beta = step.beta, M = step.M;
        const Vec3& P0 = step.P0;
        // Uniqueness from the step's own constants: for c in I, the
        // iterate x0 = x_k(c) lies in D and in P0 (|x0 - x1| <= rho),
        // ||DG(x0)^-1|| <= beta, and DG is M-Lipschitz over the convex
        // P0. Two roots w, z in P0 then satisfy
        //   ||w - z|| <= beta M sup_{xi in P0} ||xi - x0|| ||w - z||,
        // so beta M R0 < 1, R0 >= that sup, leaves one root in P0: the
        // Newton limit, and the curve point where G lies in P0. It needs
        // no regularity of the natural Jacobian over the hull of P0 and
        // G, which fails where P0 is wide (a start point far from
        // part of its region) though M is small.
        {
            bool inside = true;
            double R0 = 0;
            for (int j = 0; j < 3; ++j) {
                inside &= G[j].lo >= P0[j].lo && G[j].hi <= P0[j].hi;
                const double far =
                    std::fmin(P0[j].hi - P0[j].lo,
                              std::fmax(P0[j].hi - D_prev[j].lo, D_prev[j].hi - P0[j].lo));
                R0 = std::fmax(R0, far / step.scale[j]); // the step's norm (y = x / s)
            }
            if (inside && beta * M * R0 < 1.0) return true; // rounded up (FE_UPWARD)
        }
        Vec3 S;
        for (int j = 0; j < 3; ++j) S[j] = hull(P0[j], G[j]);
        Interval Fs[3], Js[3][4];
        pb_.FJ(box_of(p, I, S), Fs, Js);
        if (regularity_scaled(drop_column(Js, p)).regular) return true;
        // P0 holds the Newton limit for every c in I, but as a box over
        // all of I it can be far wider than the curve there (a flat,
        // slightly curved pair: small M, so K < 1/2 with a large step).
        // Krawczyk's operator on P0 keeps every root in P0 (the limits
        // among them) and shrinks it to about the curve's own extent;
        // regularity over the hull of that and G is the same argument.
        const Contracted X = contract(p, I, box_of(p, I, P0));
        if (X.empty) return false; // no root in P0: nothing is proven
        for (int j = 0; j < 3; ++j) S[j] = hull(X.X[j], G[j]);
        pb_.FJ(box_of(p, I, S), Fs, Js);
        if (regularity_scaled(drop_column(Js, p)).regular) return true;
        return false;
    };
    for (int k = 0; k <= o_.max_images; ++k) {
        const Vec3 D_prev = k == 0 ? D0 : step.image; // the iterates x_k(c)
        step = k > 0    ? pb_.kantorovich(p, I, step)
               : sloped ? pb_.kantorovich(p, I, D0, Fb)
                        : pb_.kantorovich(p, I, D0);
        ++steps_;
        if (!step.regular) {
            if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '2')
                std::fprintf(stderr, "bake: prove [%.17g, %.17g] image %d: not regular\n", lo, hi,
                             k);
            return false;
        }
        const double Fn = step.Fn, beta = step.beta, M = step.M, K = step.K;
        const Vec3 P0 = step.P0;
        if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '2')
            std::fprintf(stderr,
                         "bake: prove var %d [%.17g, %.17g] image %d: Fn %g beta %g M %g K %g\n", p,
                         lo, hi, k, Fn, beta, M, K);
        if (!std::isfinite(K)) return false;
        if (K < 0.5 && in_run_boxes(P0)) return true;
        if (K < 0.5) {
            // G from two Krawczyk steps per partly covered box first (most
            // proofs need no more), then, if the tests below fail, to
            // convergence.
            for (int steps : {2, 40}) {
                if (!G || (steps == 40 && G_steps < 40)) {
                    Vec3 g;
                    if (!enclose_curve(run, I, g, steps)) {
                        if (debugging()) std::fprintf(stderr, "bake: no curve enclosure\n");
                        return false;
                    }
                    G = g;
                    G_steps = steps;
                } else if (steps == 40) {
                    break; // G is already the converged one
                }
                if (unique(step, D_prev, *G)) return true;
            }
            if (debugging())
                std::fprintf(stderr,
                             "bake: uniqueness hull not regular: G [%g,%g] [%g,%g] [%g,%g] P0 "
                             "[%g,%g] [%g,%g] [%g,%g]\n",
                             (*G)[0].lo, (*G)[0].hi, (*G)[1].lo, (*G)[1].hi, (*G)[2].lo, (*G)[2].hi,
                             P0[0].lo, P0[0].hi, P0[1].lo, P0[1].hi, P0[2].lo, P0[2].hi);
        }
        // The paper stops when K no longer decreases. Once K < 1/2 the chain
        // is already convergent and only the uniqueness test failed; a
        // later image lies closer to the curve, so keep going.
        if (k > 0 && !(K < 0.5) && !(K < 0.95 * K_prev)) return false;
        K_prev = K;
    }
    return false;
}

// The .shobj stores a start point in single precision where that is exact
// (runtime/object/format.hpp), so the start is rounded to float before it
// is proven, and the proof holds for the value stored. Only on a region at
// least 2^-16 of its variable's domain long: the rounding (2^-24 relative)
// then moves the start a few hundredths of a percent of the distance the
// curve travels over the region, which Newton does not notice, while a
// region near a tangency or a singular point, where every digit of the start
// may count, keeps its double start.
void RegionBaker::narrow_start(const Run& run, double a, double b, std::array<double, 3>& s) const {
    const Interval dom = pb_.domain()[run.var];
    if (!o_.narrow_starts || !(b - a >= std::ldexp(dom.hi - dom.lo, -16))) return;
    for (double& x : s)
        if (std::isfinite(x) && std::fabs(x) <= double(std::numeric_limits<float>::max()))
            x = double(static_cast<float>(x));
}

// The paper's convergence(): the same start point, the parameter interval
// halved for the proof only, both halves proven. tried: [lo, hi] itself has
// already failed.
bool RegionBaker::convergence(const Run& run, double lo, double hi, const Start& st, int depth,
                              bool tried) {
    if (pb_.timed_out() || proofs_ >= proof_budget_) return false;
    if (!tried && prove(run, lo, hi, st)) return true;
    if (depth >= o_.max_proof_depth) return false;
    const double m = 0.5 * lo + 0.5 * hi;
    if (!(m > lo && m < hi)) return false;
    return convergence(run, lo, m, st, depth + 1) && convergence(run, m, hi, st, depth + 1);
}

// Covering the run greedily from its low end: each region is the longest
// provable one found by bisecting its length (the paper halves a failed
// interval instead, which stores up to twice as many regions when the
// provable length is just under a power-of-two fraction of the run).
bool RegionBaker::convergence_regions(const Run& run, std::vector<curve::ConvergenceRegion>& out) {
    RoundingGuard rounding;
    double a = run.lo;
    const double total = run.hi - run.lo;
    double last_len = 0; // the previous region's length (0: none yet)
    failed_at_ = a;
    while (a < run.hi) {
        failed_at_ = a;
        if (pb_.timed_out() || ++regions_ > o_.max_conv_regions) return false;
        // An attempt at [a, b]: s the start, g its slope (zero: a fixed
        // start), b_end the region's end as proven (a sloped start is
        // proven over [a, b] with b rounded down to binary32 first, since
        // its middle is part of what the run time computes).
        struct Try {
            std::array<double, 3> s{}, g{};
            double b_end = 0;
        };
        auto attempt = [&](double b, Try& t) {
            t.g = {0, 0, 0};
            t.b_end = b;
            t.s = start_point(run, 0.5 * a + 0.5 * b);
            narrow_start(run, a, b, t.s);
            const Start fixed{t.s, {0, 0, 0}, a, b};
            // [a, b] in one proof from a fixed start first: most regions
            // need no more (every one of the tire's 842 and wheel0's 124).
            if (prove(run, a, b, fixed)) return true;
            // Then in pieces, the ones at both ends at the finest split
            // first: they lie farthest from the start point and fail first
            // when [a, b] is too long, and convergence() would otherwise
            // prove all of one half before it reached the failing end of
            // the other.
            auto pieces = [&](const Start& x, double e) {
                const double leaf = std::ldexp(e - a, -o_.max_proof_depth);
                if (leaf > 0 && a + leaf < e &&
                    (!prove(run, a, a + leaf, x) || !prove(run, e - leaf, e, x)))
                    return false;
                return convergence(run, a, e, x, 0, true);
            };
            if (!o_.start_slopes) return pieces(fixed, b);
            // With start slopes on, the fixed start's pieces get a budget:
            // beyond it a slope, 16 bytes, is the cheaper proof (the pieces
            // are what cost the bake its time), and where they fit in it a
            // slope would buy nothing the object needs.
            proof_budget_ = proofs_ + kFixedProofs;
            const bool ok = pieces(fixed, b);
            const bool over = proofs_ >= proof_budget_;
            proof_budget_ = UINT64_MAX;
            if (ok) return true;
            // From the tangent line at the middle: where the curve moves
            // across [a, b] farther than a fixed start's Newton steps reach,
            // F along the line is second order in b - a. Its end is rounded
            // as stored first, since its middle is part of what the run time
            // computes.
            Try u;
            u.b_end = b < run.hi ? float_below(a, b) : b;
            const double m = middle_nearest(a, u.b_end);
            u.s = start_point(run, m);
            narrow_start(run, a, u.b_end, u.s);
            u.g = tangent_slope(run, m, u.s);
            const Start sloped{u.s, u.g, a, u.b_end};
            if (sloped.sloped() && (prove(run, a, u.b_end, sloped) || pieces(sloped, u.b_end))) {
                t = u;
                return true;
            }
            // No slope proves it: the fixed start's pieces without a budget,
            // as with slopes off.
            return over && pieces(fixed, b);
        };
        Try t;
        if (attempt(run.hi, t)) { // the rest of the run (b_end is run.hi)
            out.push_back({a, t.b_end, t.s, t.g});
            break;
        }
        double good = 0, bad = run.hi - a;
        Try good_t;
        // The previous region's length first, when it is shorter than what
        // is left: along a run the provable length changes slowly, and each
        // halving from the whole remainder down to it is a failed attempt.
        // Proven, it is lengthened by bisection towards twice itself at most
        // (2 * last_len is not tried: it only bounds the bisection).
        if (last_len > 0 && last_len < 0.5 * bad) {
            if (attempt(a + last_len, t)) {
                good = last_len, good_t = t;
                bad = std::fmin(bad, 2 * last_len);
            } else {
                bad = last_len;
            }
        }
        // Halve until something is proven, then bisect between the two.
        for (int depth = 0; good == 0 && depth < o_.max_conv_depth; ++depth) {
            const double len = 0.5 * bad;
            if (!(a + len > a)) break;
            if (attempt(a + len, t))
                good = len, good_t = t;
            else
                bad = len;
        }
        if (good == 0) {
            if (debugging())
                std::fprintf(stderr, "bake: no convergence region for var %d from %.17g\n", run.var,
                             a);
            return false;
        }
        for (int it = 0; it < o_.conv_refinements && bad - good > 0.02 * total; ++it) {
            const double len = 0.5 * good + 0.5 * bad;
            if (attempt(a + len, t))
                good = len, good_t = t;
            else
                bad = len;
        }
        // The .shobj stores a meeting point exact in binary32 in 4 bytes
        // instead of 8: the largest float not above a + good, when it is
        // above a, ends the region. Every c in [a, a + good] was proven, so
        // every c in the shorter region is. A sloped start was proven over
        // its own end, already rounded (its middle must not move).
        const bool sloped = good_t.g[0] != 0 || good_t.g[1] != 0 || good_t.g[2] != 0;
        const double b = sloped ? good_t.b_end : float_below(a, a + good);
        out.push_back({a, b, good_t.s, good_t.g});
        last_len = b - a;
        a = b;
    }
    return true;
}

// Stage 4: a piece's arcs cut into runs of one common regular variable.
std::vector<Run> runs_of(const PairBaker& pb, const Piece& piece,
                         const std::vector<AcceptedBox>& boxes) {
    RoundingGuard rounding;
    std::vector<Arc> arcs = piece.arcs;
    const size_t n = arcs.size();
    auto crossing = [&](const Arc& a, int end) -> const Crossing& {
        return boxes[a.box].crossings[end ? a.c1 : a.c0];
    };
    // The periodic variables whose seam the crossing lies on (within a hair):
    // a region of such a variable cannot run across it.
    auto seam_vars = [&](const Crossing& c) -> uint8_t {
        uint8_t m = 0;
        for (int v = 0; v < 4; ++v) {
            if (!pb.periodic(v)) continue;
            const Interval d = pb.domain()[v];
            const double tol = 1e-9 * width(d);
            if (c.box[v].lo <= d.lo + tol || c.box[v].hi >= d.hi - tol) m |= uint8_t(1u << v);
        }
        return m;
    };
    // A cycle starts where the variable must change anyway.
    if (piece.closed) {
        size_t start = 0;
        for (size_t i = 0; i < n; ++i) {
            const Arc& prev = arcs[(i + n - 1) % n];
            const uint8_t m = boxes[prev.box].mask & boxes[arcs[i].box].mask;
            if (m == 0 || seam_vars(crossing(arcs[i], 0)) != 0) {
                start = i;
                break;
            }
        }
        std::rotate(arcs.begin(), arcs.begin() + long(start), arcs.end());
    }
    std::vector<Run> runs;
    size_t i = 0;
    while (i < n) {
        uint8_t cand = boxes[arcs[i].box].mask;
        size_t j = i + 1;
        while (j < n) {
            // A run ends at a seam of any variable: across it a dependent
            // value jumps by the period, and the enclosures of the proofs
            // would hull both copies.
            if (seam_vars(crossing(arcs[j], 0)) != 0) break;
            const uint8_t next = cand & boxes[arcs[j].box].mask;
            if (next == 0) break;
            cand = next;
            ++j;
        }
        // Prefer the variable along which the run moves farthest: the other
        // (dependent) variables then change least per unit of it, so a start
        // point stays close to the curve over a longer stretch and the
        // convergence regions are longer.
        int var = std::countr_zero(unsigned(cand));
        double best = -1;
        for (int v = 0; v < 4; ++v) {
            if (!(cand & (1u << v))) continue;
            const double a = mid(crossing(arcs[i], 0).box[v]);
            const double b = mid(crossing(arcs[j - 1], 1).box[v]);
            const double s = std::fabs(b - a);
            if (s > best) best = s, var = v;
        }
        Run r;
        r.var = var;
        const Interval first = crossing(arcs[i], 0).box[var];
        const Interval last = crossing(arcs[j - 1], 1).box[var];
        const bool up = mid(last) > mid(first);
        // The inner end of each end crossing's interval: every value of the
        // region then has its curve point inside the run's boxes.
        const double a = up ? first.hi : first.lo;
        const double b = up ? last.lo : last.hi;
        r.lo = std::min(a, b);
        r.hi = std::max(a, b);
        for (size_t t = i; t < j; ++t) {
            r.boxes.push_back(arcs[t].box);
            const Interval x = crossing(arcs[t], 0).box[var], y = crossing(arcs[t], 1).box[var];
            r.range.push_back({std::min(x.lo, y.lo), std::max(x.hi, y.hi)});
        }
        if (r.hi > r.lo) runs.push_back(std::move(r));
        i = j;
    }
    // A cycle whose first and last runs continue each other (same variable,
    // meeting at the start) is one run.
    if (piece.closed && runs.size() > 1 && runs.front().var == runs.back().var) {
        Run& f = runs.front();
        const Run& l = runs.back();
        if (l.hi == f.lo || l.lo == f.hi || std::fabs(l.hi - f.lo) < 1e-12 ||
            std::fabs(l.lo - f.hi) < 1e-12) {
            f.lo = std::min(f.lo, l.lo);
            f.hi = std::max(f.hi, l.hi);
            f.boxes.insert(f.boxes.begin(), l.boxes.begin(), l.boxes.end());
            f.range.insert(f.range.begin(), l.range.begin(), l.range.end());
            runs.pop_back();
        }
    }
    return runs;
}

} // namespace detail
} // namespace shapes::bake
