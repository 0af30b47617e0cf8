// Interval soundness of the bake's proof step at the bake's own level:
// bake::kantorovich_step (shapes/bake.hpp) on inputs taken from real bakes,
// its claims checked against the scene's equations in 192-bit MPFR
// (mpfr_model.hpp: the compiler's expression graph and its symbolic
// derivatives, independent of the generated interval code under test).
//
// Inputs, per scene: a convergence region of the baked CurveSet gives the
// pair, the parameterizing variable and a start point s (the curve point at
// the region's middle); I is a random sub-interval of the region (widths
// from 1e-6 of it to all of it), or one about the region's middle (widths
// from 1e-16 of it down to a point: F is at rounding level there), now and
// then the whole region or the whole parameterization region; D is s, or a
// box about s with random half-widths up to 1e-2, or the Newton image of
// the previous step (the chain D, image, image of image, ... that the
// bake's prove() walks). fscale is the bake's: 2^-ilogb(CurveSet::scale).
//
// For every regular step, at random points (each coordinate an end point of
// its interval now and then, where extremes of nearly linear functions lie),
// with F scaled by fscale and A = D_{-u_var}F (scaled), in the step's
// equilibrated variables y = x / scale (S = diag(scale): the norms are
// those of y, A S and the second derivatives times s_j s_l; x stays x):
//   Fn:    |C F(c, x0)|_inf <= Fn                     (c in I, x0 in D);
//   image: x0 - A(c, x0)^-1 F(c, x0) lies in `image`  (c in I, x0 in D);
//   ball:  the ball of radius |S^-1 A^-1 F|_inf (in y) about that image lies
//          in P0 (what Kantorovich needs of P0: the Lipschitz bound must
//          hold there);
//   beta:  |(C A(c, x) S)^-1|_inf <= beta             (c in I, x in D);
//   M:     |C (A(c, x) - A(c, y)) S|_inf <= M |S^-1 (x - y)|_inf (c in I,
//          x, y in P0), and its limit y -> x, max over |v|_inf = 1 of
//          |C D_y (A S)(c, x)[v]|_inf <= M, exact from the symbolic second
//          derivatives;
//   K:     Fn beta^2 M <= K.
// The chained form (kantorovich_step from the previous step, whose Fn is
// the Taylor bounds F_next of the step before) claims Fn only at the chain's
// Newton iterates: check_chain follows, for sampled c, the iterates from the
// start point (exact Newton images rounded to double, as the run time's
// steps are) and checks |C F| <= Fn, each iterate inside the previous image,
// each exact image inside the image, and |F_i| <= F_next[i] at the next one.
//
// Margins. The reference is the graph evaluated at 192 bits with correctly
// rounded operations on values below 2^4 (scaled units), a few hundred
// operations deep: its absolute error is below 2^-180 of the magnitude of
// what is compared, times a condition factor (|C|_inf for C F, beta |C|_inf
// for the Newton image), which the margins' magnitudes include. Each exact
// value is compared with its double bound widened by the smaller of 2^-120
// times that magnitude and one ulp of the bound: far above the reference's
// error, never more than one ulp. The test also counts the samples that hold
// only within the margin (a bound on a knife's edge); there are none.
//
// Negative controls: the same exact values judged against deliberately
// broken steps must be caught, so the checker is not vacuous: Fn halved, the
// image shrunk to its middle half and M quartered on a quarter of the steps
// at least, beta halved on every step with beta < 3/2 (there beta / 2 <
// 1 / (1 + ||I - C A||) <= |(C A)^-1|, a certain violation); and Fn, beta or
// the image's ends 4 ulps too tight on a few steps in all (where the bound is
// that sharp), so the margin hides no error of a few ulps. The image allows
// for the run time's double step beyond the exact image (image_slack, about
// 1e-12); its ends move in by that first. A chained Fn divided by 2^20 must
// be caught on a quarter of the chained steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "bake_check.hpp"

namespace {

using namespace shapes;
using namespace shapes::test;

using RVec = std::array<Real, 3>;
using RMat = std::array<std::array<Real, 3>, 3>;
using PMat = std::array<std::array<double, 3>, 3>;
using DVec = std::array<double, 3>;
using IVec = std::array<Interval, 3>;

// ---------------------------------------------------------------- MPFR helpers

bool le(const Real& a, const Real& b) {
    return mpfr_cmp(a.get(), b.get()) <= 0;
}
Real rmax(const Real& a, const Real& b) {
    return mpfr_cmp(a.get(), b.get()) >= 0 ? a : b;
}
bool finite(const RVec& v) {
    return v[0].finite() && v[1].finite() && v[2].finite();
}
Real norm_inf(const RVec& v) {
    return rmax(rmax(abs(v[0]), abs(v[1])), abs(v[2]));
}
Real norm_inf(const RMat& m) {
    Real n(0.0);
    for (const auto& row : m) n = rmax(n, abs(row[0]) + abs(row[1]) + abs(row[2]));
    return n;
}
RVec mul(const PMat& C, const RVec& v) {
    RVec r;
    for (int i = 0; i < 3; ++i)
        r[i] = Real(C[i][0]) * v[0] + Real(C[i][1]) * v[1] + Real(C[i][2]) * v[2];
    return r;
}
RMat mul(const PMat& C, const RMat& A) {
    RMat r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            r[i][j] = Real(C[i][0]) * A[0][j] + Real(C[i][1]) * A[1][j] + Real(C[i][2]) * A[2][j];
    return r;
}
// The inverse by the adjugate; false when singular (or not finite).
bool inverse(const RMat& m, RMat& inv) {
    const auto cof = [&](int i0, int i1, int j0, int j1) {
        return m[i0][j0] * m[i1][j1] - m[i0][j1] * m[i1][j0];
    };
    const Real c00 = cof(1, 2, 1, 2), c01 = cof(1, 2, 2, 0), c02 = cof(1, 2, 0, 1);
    const Real det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    if (!det.finite() || det.cmp(0.0) == 0) return false;
    inv[0][0] = c00 / det;
    inv[1][0] = c01 / det;
    inv[2][0] = c02 / det;
    inv[0][1] = cof(0, 2, 2, 1) / det;
    inv[1][1] = cof(0, 2, 0, 2) / det;
    inv[2][1] = cof(0, 2, 1, 0) / det;
    inv[0][2] = cof(0, 1, 1, 2) / det;
    inv[1][2] = cof(0, 1, 2, 0) / det;
    inv[2][2] = cof(0, 1, 0, 1) / det;
    return true;
}
RVec solve(const RMat& A, const RVec& b, bool& ok) {
    RMat inv;
    ok = inverse(A, inv);
    RVec x;
    if (!ok) return x;
    for (int i = 0; i < 3; ++i) x[i] = inv[i][0] * b[0] + inv[i][1] * b[1] + inv[i][2] * b[2];
    return x;
}

// One ulp of |b| (the spacing above it).
double ulp(double b) {
    const double a = std::fabs(b);
    return std::nextafter(a, INFINITY) - a;
}
// The margin of the header comment: min(2^-120 magnitude, one ulp of the bound).
double margin(double bound, double magnitude) {
    return std::min(std::ldexp(std::max(1.0, magnitude), -120), ulp(bound));
}

std::string fmt(double x) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", x);
    return b;
}
std::string fmt(Interval x) {
    return "[" + fmt(x.lo) + ", " + fmt(x.hi) + "]";
}
std::string fmt(const DVec& x) {
    return "(" + fmt(x[0]) + ", " + fmt(x[1]) + ", " + fmt(x[2]) + ")";
}
std::string fmt(const IVec& x) {
    return "(" + fmt(x[0]) + ", " + fmt(x[1]) + ", " + fmt(x[2]) + ")";
}
std::string fmt(const Real& x) {
    char b[80];
    mpfr_snprintf(b, sizeof b, "%.30Rg", x.get());
    return b;
}

// ---------------------------------------------------------------- exact F

// F of one pair in MPFR, scaled by fscale (exact: a power of two), as a
// function of the parameter c = u_var and the dependent variables x.
class Exact {
  public:
    Exact(MpfrModel& model, const bake::PairDesc& pair, int var, double fscale)
        : model_(model), a_(pair.a), b_(pair.b), var_(var), fscale_(fscale) {
        for (int j = 0, n = 0; j < 4; ++j)
            if (j != var) dep_[n++] = j;
    }
    // The column scales of the step being judged (exact: powers of two).
    void set_scale(const std::array<double, 3>& s) { scale_ = s; }
    // F and A = D_{-u_var}F S at (c, x); with H, the second derivatives
    // H[i][j][l] = d2F_i / dx_j dx_l s_j s_l over the dependent variables:
    // those of the step's variables y = x / scale.
    void at(double c, const DVec& x, RVec& F, RMat& A, std::array<RMat, 3>* H = nullptr) {
        std::array<Real, 4> u;
        u[var_] = Real(c);
        for (int n = 0; n < 3; ++n) u[dep_[n]] = Real(x[n]);
        R3 f;
        std::array<std::array<Real, 4>, 3> J;
        std::array<std::array<std::array<Real, 4>, 4>, 3> h;
        model_.pair(a_, b_, u, f, J, H ? &h : nullptr);
        for (int i = 0; i < 3; ++i) {
            F[i] = fscale_ * f[i];
            for (int n = 0; n < 3; ++n) A[i][n] = fscale_ * J[i][dep_[n]] * Real(scale_[n]);
            if (H)
                for (int n = 0; n < 3; ++n)
                    for (int m = 0; m < 3; ++m)
                        (*H)[i][n][m] =
                            fscale_ * h[i][dep_[n]][dep_[m]] * Real(scale_[n] * scale_[m]);
        }
    }

    // The curve's tangent at (c, x): g = -A^-1 F_p, exact, then rounded to
    // binary32 as the bake stores a start slope.
    bool tangent(double c, const DVec& x, std::array<double, 3>& g) {
        std::array<Real, 4> u;
        u[var_] = Real(c);
        for (int n = 0; n < 3; ++n) u[dep_[n]] = Real(x[n]);
        R3 f;
        std::array<std::array<Real, 4>, 3> J;
        model_.pair(a_, b_, u, f, J, nullptr);
        RMat A;
        RVec Fp;
        for (int i = 0; i < 3; ++i) {
            Fp[i] = J[i][var_];
            for (int n = 0; n < 3; ++n) A[i][n] = J[i][dep_[n]];
        }
        bool ok = false;
        const RVec h = solve(A, Fp, ok);
        if (!ok) return false;
        for (int n = 0; n < 3; ++n) {
            g[n] = double(static_cast<float>(-h[n].to_double()));
            if (!std::isfinite(g[n])) return false;
        }
        return true;
    }

  private:
    MpfrModel& model_;
    int a_, b_, var_;
    std::array<int, 3> dep_{};
    Real fscale_;
    std::array<double, 3> scale_{1, 1, 1};
};

// ---------------------------------------------------------------- inputs

struct Input {
    std::string scene;
    int pair = 0, var = 0;
    Interval I;
    IVec D;
    double fscale = 1;
    std::string kind; // how it was made
    std::string describe() const {
        return scene + " pair " + std::to_string(pair) + " var " + std::to_string(var) + " (" +
               kind + "): kantorovich_step(kernels, " + std::to_string(pair) + ", " +
               std::to_string(var) + ", I = " + fmt(I) + ", D = " + fmt(D) +
               ", fscale = " + fmt(fscale) + ")";
    }
};

// Uniform doubles from the generator's bits (the same on every library).
struct Rng {
    std::mt19937_64 g;
    explicit Rng(uint64_t seed) : g(seed) {}
    double unit() { return double(g() >> 11) * 0x1p-53; }
    int below(int n) { return int(g() % uint64_t(n)); }
    // A point of X: an end point a quarter of the time, else uniform.
    double in(Interval X) {
        const int k = below(8);
        if (k == 0) return X.lo;
        if (k == 1) return X.hi;
        return std::clamp(X.lo + (X.hi - X.lo) * unit(), X.lo, X.hi);
    }
    DVec in(const IVec& X) { return {in(X[0]), in(X[1]), in(X[2])}; }
};

// ---------------------------------------------------------------- sampling

// The exact values at the sample points of one step; the points depend only
// on I, D and the step's P0, the values on C too (never on the bounds), so
// broken copies of the step can be judged on the same values.
struct Values {
    struct AtD { // c in I, x0 in D
        double c;
        DVec x0;
        Real g;   // |C F(c, x0)|_inf
        RVec x1;  // x0 - A^-1 F
        Real h;   // |A^-1 F|_inf
        Real inv; // |(C A(c, x0))^-1|_inf
        bool ok;  // A regular, every value finite
    };
    struct Pair { // c in I, x != y in P0
        double c;
        DVec x, y;
        Real diff, dist; // |C (A(x) - A(y))|_inf, |x - y|_inf
        bool ok;
    };
    struct AtP0 { // c in I, x in P0
        double c;
        DVec x;
        Real L; // max_{|v| = 1} |C D_x A [v]|_inf
        bool ok;
    };
    std::vector<AtD> d;
    std::vector<Pair> pairs;
    std::vector<AtP0> p0;
};

constexpr int kPointsD = 12, kPairs = 8, kPointsP0 = 4;

Values sample(Exact& ex, const Input& in, const bake::KantorovichStep& st, uint64_t seed) {
    Rng rng(seed);
    Values v;
    ex.set_scale(st.scale);
    for (int s = 0; s < kPointsD; ++s) {
        Values::AtD p;
        p.c = rng.in(in.I);
        p.x0 = rng.in(in.D);
        RVec F;
        RMat A;
        ex.at(p.c, p.x0, F, A);
        p.g = norm_inf(mul(st.C, F));
        bool ok = false;
        const RVec h = solve(A, F, ok); // the step in y
        RMat CA = mul(st.C, A), CAinv;
        ok = ok && inverse(CA, CAinv);
        if (ok) {
            for (int j = 0; j < 3; ++j) p.x1[j] = Real(p.x0[j]) - h[j] * Real(st.scale[j]);
            p.h = norm_inf(h);
            p.inv = norm_inf(CAinv);
        }
        p.ok = ok && p.g.finite() && finite(p.x1) && p.h.finite() && p.inv.finite();
        v.d.push_back(p);
    }
    const bool p0_set = std::isfinite(st.P0[0].lo) && std::isfinite(st.P0[0].hi) &&
                        std::isfinite(st.P0[1].lo) && std::isfinite(st.P0[1].hi) &&
                        std::isfinite(st.P0[2].lo) && std::isfinite(st.P0[2].hi);
    if (!p0_set) return v;
    for (int s = 0; s < kPairs; ++s) {
        Values::Pair p;
        p.c = rng.in(in.I);
        p.x = rng.in(st.P0);
        if (s % 2 == 0) {
            p.y = rng.in(st.P0);
        } else { // close pairs: the Lipschitz quotient near its local value
            const double t = std::pow(10.0, -1 - 8 * rng.unit());
            for (int j = 0; j < 3; ++j) {
                const double w = st.P0[j].hi - st.P0[j].lo;
                p.y[j] =
                    std::clamp(p.x[j] + (2 * rng.unit() - 1) * t * w, st.P0[j].lo, st.P0[j].hi);
            }
        }
        RVec F;
        RMat Ax, Ay, Dif;
        ex.at(p.c, p.x, F, Ax);
        ex.at(p.c, p.y, F, Ay);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) Dif[i][j] = Ax[i][j] - Ay[i][j];
        p.diff = norm_inf(mul(st.C, Dif));
        RVec d;
        for (int j = 0; j < 3; ++j) d[j] = (Real(p.x[j]) - Real(p.y[j])) / Real(st.scale[j]);
        p.dist = norm_inf(d);
        p.ok = p.diff.finite() && p.dist.cmp(0.0) > 0;
        v.pairs.push_back(p);
    }
    for (int s = 0; s < kPointsP0; ++s) {
        Values::AtP0 p;
        p.c = rng.in(in.I);
        p.x = rng.in(st.P0);
        RVec F;
        RMat A;
        std::array<RMat, 3> H;
        ex.at(p.c, p.x, F, A, &H);
        // (C D_x A [v])_ij = sum_l (C H)_ijl v_l; the norm is convex in v,
        // so its maximum over the unit cube is at a vertex.
        std::array<RMat, 3> CH; // CH[i][j][l]
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                for (int l = 0; l < 3; ++l)
                    CH[i][j][l] = Real(st.C[i][0]) * H[0][j][l] + Real(st.C[i][1]) * H[1][j][l] +
                                  Real(st.C[i][2]) * H[2][j][l];
        Real L(0.0);
        for (int vert = 0; vert < 8; ++vert) {
            const Real s0(vert & 1 ? -1.0 : 1.0), s1(vert & 2 ? -1.0 : 1.0),
                s2(vert & 4 ? -1.0 : 1.0);
            for (int i = 0; i < 3; ++i) {
                Real row(0.0);
                for (int j = 0; j < 3; ++j)
                    row = row + abs(CH[i][j][0] * s0 + CH[i][j][1] * s1 + CH[i][j][2] * s2);
                L = rmax(L, row);
            }
        }
        p.L = L;
        p.ok = L.finite();
        v.p0.push_back(p);
    }
    return v;
}

// ---------------------------------------------------------------- judging

enum Claim { kFn, kImage, kBall, kBeta, kLip, kLipD, kK, kUndefined, kClaims };
const char* const kClaimName[kClaims] = {"Fn",        "image",          "ball in P0", "beta",
                                         "M (pairs)", "M (derivative)", "K",          "undefined"};

struct Verdict {
    std::array<long, kClaims> checked{}, violated{}, in_margin{};
    std::array<std::string, kClaims> first; // the first violation of each claim
    // Tightness: the largest sampled exact value over its bound.
    double fn_ratio = 0, beta_ratio = 0, lip_ratio = 0;
};

// Judges `st` (possibly a broken copy of the step the values were sampled
// for: the same C) on the exact values.
Verdict judge(const bake::KantorovichStep& st, const Values& v) {
    Verdict r;
    const auto fail = [&](Claim c, const std::string& msg) {
        if (r.violated[c]++ == 0) r.first[c] = msg;
    };
    // a <= b exactly, or within the margin m (counted: a bound that holds
    // only within the reference's margin is worth knowing about).
    const auto at_most = [&](Claim c, const Real& a, const Real& b, double m) {
        if (le(a, b)) return true;
        if (!le(a, b + Real(m))) return false;
        ++r.in_margin[c];
        return true;
    };
    double normC = 0;
    for (const auto& row : st.C)
        normC = std::max(normC, std::fabs(row[0]) + std::fabs(row[1]) + std::fabs(row[2]));
    const bool image_set =
        std::isfinite(st.Fn) && std::isfinite(st.beta) && std::isfinite(st.beta * st.Fn);
    for (const Values::AtD& p : v.d) {
        const std::string at = " at c = " + fmt(p.c) + ", x0 = " + fmt(p.x0);
        if (!p.ok) {
            fail(kUndefined, "F or A not finite, or A singular" + at);
            continue;
        }
        ++r.checked[kFn];
        if (!at_most(kFn, p.g, Real(st.Fn), margin(st.Fn, normC)))
            fail(kFn, "|C F|_inf = " + fmt(p.g) + " > Fn = " + fmt(st.Fn) + at);
        r.fn_ratio = std::max(r.fn_ratio, p.g.to_double() / st.Fn);
        ++r.checked[kBeta];
        if (!at_most(kBeta, p.inv, Real(st.beta), margin(st.beta, st.beta)))
            fail(kBeta, "|(C A)^-1|_inf = " + fmt(p.inv) + " > beta = " + fmt(st.beta) + at);
        r.beta_ratio = std::max(r.beta_ratio, p.inv.to_double() / st.beta);
        if (!image_set) continue;
        for (int j = 0; j < 3; ++j) {
            const double mag = std::max(std::fabs(p.x0[j]), normC * st.beta);
            const Interval X = st.image[j], P = st.P0[j];
            ++r.checked[kImage];
            if (!at_most(kImage, Real(X.lo), p.x1[j], margin(X.lo, mag)) ||
                !at_most(kImage, p.x1[j], Real(X.hi), margin(X.hi, mag)))
                fail(kImage, "Newton image x1[" + std::to_string(j) + "] = " + fmt(p.x1[j]) +
                                 " outside image " + fmt(X) + at);
            ++r.checked[kBall];
            const Real hx = p.h * Real(st.scale[j]); // the ball's radius in x_j
            if (!at_most(kBall, Real(P.lo), p.x1[j] - hx, margin(P.lo, mag)) ||
                !at_most(kBall, p.x1[j] + hx, Real(P.hi), margin(P.hi, mag)))
                fail(kBall, "x1[" + std::to_string(j) + "] = " + fmt(p.x1[j]) +
                                " +- |h| = " + fmt(p.h) + " leaves P0 " + fmt(P) + at);
        }
    }
    for (const Values::Pair& p : v.pairs) {
        const std::string at = " at c = " + fmt(p.c) + ", x = " + fmt(p.x) + ", y = " + fmt(p.y);
        if (!p.ok) {
            if (!p.diff.finite()) fail(kUndefined, "A not finite" + at);
            continue;
        }
        ++r.checked[kLip];
        const Real bound = Real(st.M) * p.dist;
        const double m =
            std::min(std::ldexp(std::max(1.0, normC), -120), ulp(st.M) * p.dist.to_double());
        if (!at_most(kLip, p.diff, bound, m))
            fail(kLip, "|C (A(x) - A(y))|_inf = " + fmt(p.diff) +
                           " > M |x - y|_inf = " + fmt(bound) + " (M = " + fmt(st.M) + ")" + at);
        r.lip_ratio = std::max(r.lip_ratio, (p.diff / p.dist).to_double() / st.M);
    }
    for (const Values::AtP0& p : v.p0) {
        const std::string at = " at c = " + fmt(p.c) + ", x = " + fmt(p.x);
        if (!p.ok) {
            fail(kUndefined, "second derivatives not finite" + at);
            continue;
        }
        ++r.checked[kLipD];
        if (!at_most(kLipD, p.L, Real(st.M), margin(st.M, std::max(1.0, st.M))))
            fail(kLipD, "max_v |C D_x A [v]|_inf = " + fmt(p.L) + " > M = " + fmt(st.M) + at);
        r.lip_ratio = std::max(r.lip_ratio, p.L.to_double() / st.M);
    }
    if (std::isfinite(st.K)) {
        ++r.checked[kK];
        const Real k = Real(st.Fn) * Real(st.beta) * Real(st.beta) * Real(st.M);
        if (!at_most(kK, k, Real(st.K), margin(st.K, st.K)))
            fail(kK, "Fn beta^2 M = " + fmt(k) + " > K = " + fmt(st.K));
    }
    return r;
}

// ---------------------------------------------------------------- the test

// Broken copies of a step, each of which a sound checker must catch (at
// least on some inputs: a bound with slack may survive halving).
enum Mutation {
    kHalfFn,
    kShrunkImage,
    kHalfBeta,
    kQuarterM,
    kFnUlps,    // Fn 4 ulps lower
    kImageUlps, // each end of the image 4 ulps inwards
    kBetaUlps,  // beta 4 ulps lower
    kMutations
};
const char* const kMutationName[kMutations] = {
    "Fn / 2",      "image shrunk to its middle half",   "beta / 2",     "M / 4",
    "Fn - 4 ulps", "image ends slack + 4 ulps inwards", "beta - 4 ulps"};
double ulps_towards(double x, double to, int n) {
    for (int i = 0; i < n; ++i) x = std::nextafter(x, to);
    return x;
}
bake::KantorovichStep mutate(bake::KantorovichStep st, Mutation m) {
    switch (m) {
    case kHalfFn:
        st.Fn *= 0.5;
        break;
    case kShrunkImage:
        for (Interval& x : st.image) {
            const double q = 0.25 * (x.hi - x.lo);
            x = Interval(x.lo + q, x.hi - q);
        }
        break;
    case kHalfBeta:
        st.beta *= 0.5;
        break;
    case kQuarterM:
        st.M *= 0.25;
        break;
    case kFnUlps:
        st.Fn = ulps_towards(st.Fn, 0.0, 4);
        break;
    case kImageUlps:
        // The ends move in by the allowance for the run time's double step
        // (image_slack, a lower bound of what the step added beyond the
        // exact image, in y: times scale[j] in x_j) and then 4 ulps.
        for (int j = 0; j < 3; ++j) {
            Interval& x = st.image[j];
            const double slack = st.image_slack * st.scale[j];
            const double lo = ulps_towards(x.lo + slack, INFINITY, 4),
                         hi = ulps_towards(x.hi - slack, -INFINITY, 4);
            if (lo <= hi) x = Interval(lo, hi);
        }
        break;
    case kBetaUlps:
        st.beta = ulps_towards(st.beta, 0.0, 4);
        break;
    default:
        break;
    }
    return st;
}

// Whether the claim a mutation breaks was reported as violated.
bool caught_by(const Verdict& v, Mutation m) {
    switch (m) {
    case kHalfFn:
    case kFnUlps:
        return v.violated[kFn] > 0;
    case kShrunkImage:
    case kImageUlps:
        return v.violated[kImage] > 0;
    case kHalfBeta:
    case kBetaUlps:
        return v.violated[kBeta] > 0;
    case kQuarterM:
        return v.violated[kLip] + v.violated[kLipD] > 0;
    default:
        return false;
    }
}

struct SceneCounts {
    long inputs = 0, steps = 0, regular = 0, chained = 0, point_D = 0, centred = 0;
    long anisotropic = 0; // regular steps whose column scales differ by 8 or more
    double bake_s = 0;
    std::array<long, kClaims> checked{}, violated{}, in_margin{};
    std::array<long, kMutations> caught{};
    long beta_small = 0, beta_small_caught = 0; // steps with beta < 3/2; caught by beta / 2
    std::vector<double> fn_ratio, beta_ratio, lip_ratio;
    // The chained form (kantorovich_step from the previous step), judged on
    // the Newton iterates from the start point: samples, violations, and the
    // steps on which Fn / 2^20 (a broken chained bound) was caught.
    long chain_steps = 0, chain_samples = 0, chain_violated = 0, chain_caught = 0;
    std::string chain_first;
};

// The chained steps from a point D (the start point): for sampled c in I,
// the iterates from s (each the exact Newton image of the last, rounded to
// double as the run time's would be) must satisfy |C F(c, x_k)|_inf <= Fn_k,
// lie in the step's D (the previous image), and have their next iterate in
// the step's image; F_next must bound |F_i| at that next (rounded) iterate.
void check_chain(const SceneRun& run, Exact& ex, const Input& in, Rng& rng, SceneCounts& out) {
    std::vector<bake::KantorovichStep> steps;
    steps.push_back(
        bake::kantorovich_step(run.module.kernels, in.pair, in.var, in.I, in.D, in.fscale));
    for (int k = 1; k < 4 && steps.back().regular && std::isfinite(steps.back().K); ++k)
        steps.push_back(bake::kantorovich_step(run.module.kernels, in.pair, in.var, in.I,
                                               steps.back(), in.fscale));
    if (!steps.back().regular) steps.pop_back();
    if (steps.size() < 2) return;
    out.chain_steps += long(steps.size()) - 1;
    std::vector<bool> caught(steps.size(), false);
    const auto fail = [&](const std::string& msg) {
        if (out.chain_violated++ == 0) out.chain_first = in.describe() + ": " + msg;
    };
    for (int n = 0; n < kPointsD; ++n) {
        const double c = rng.in(in.I);
        DVec x{in.D[0].lo, in.D[1].lo, in.D[2].lo};
        for (size_t k = 0; k < steps.size(); ++k) {
            const bake::KantorovichStep& st = steps[k];
            const std::string at =
                " at chain step " + std::to_string(k) + ", c = " + fmt(c) + ", x = " + fmt(x);
            RVec F;
            RMat A;
            ex.set_scale(st.scale);
            ex.at(c, x, F, A);
            bool ok = false;
            const RVec h = solve(A, F, ok); // the step in y
            if (!ok || !finite(h)) break;
            const Real g = norm_inf(mul(st.C, F));
            ++out.chain_samples;
            if (k > 0) {
                for (int j = 0; j < 3; ++j)
                    if (!(x[j] >= steps[k - 1].image[j].lo && x[j] <= steps[k - 1].image[j].hi))
                        fail("iterate outside the previous image" + at);
                if (!le(g, Real(st.Fn))) fail("|C F| = " + fmt(g) + " > Fn = " + fmt(st.Fn) + at);
                if (!le(g, Real(st.Fn * 0x1p-20))) caught[k] = true;
            }
            DVec next;
            for (int j = 0; j < 3; ++j) {
                const Real x1 = Real(x[j]) - h[j] * Real(st.scale[j]);
                if (!le(Real(st.image[j].lo), x1) || !le(x1, Real(st.image[j].hi)))
                    fail("Newton image outside image" + at);
                next[j] = x1.to_double();
            }
            RVec F1;
            RMat A1;
            ex.at(c, next, F1, A1);
            for (int i = 0; i < 3; ++i)
                if (!le(abs(F1[i]), Real(st.F_next[i])))
                    fail("|F_" + std::to_string(i) + "(x1)| = " + fmt(abs(F1[i])) +
                         " > F_next = " + fmt(st.F_next[i]) + at);
            x = next;
        }
    }
    for (size_t k = 1; k < steps.size(); ++k) out.chain_caught += caught[k];
}

double median(std::vector<double> v) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}
double maximum(const std::vector<double>& v) {
    return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

constexpr int kInputs = 250; // per scene; each chain adds up to 3 more steps

SceneCounts check_scene(const std::string& name, uint64_t seed) {
    SceneCounts out;
    std::unique_ptr<SceneRun> run = bake_scene(name);
    if (!run) return out;
    out.bake_s = run->bake_s;
    EXPECT_EQ(run->result.objects.size(), 1u) << name;
    if (run->result.objects.empty()) return out;
    const curve::CurveSet& cs = run->result.objects[0].curves;
    EXPECT_FALSE(cs.conv.empty()) << name << ": no convergence regions baked";
    if (cs.conv.empty()) return out;
    const double fscale = std::ldexp(1.0, -std::ilogb(cs.scale));
    // Every convergence region with its parameterization region and pair.
    struct Where {
        int pair, region;
        uint32_t conv;
    };
    std::vector<Where> where;
    for (const curve::Curve& cv : cs.curves)
        for (uint32_t r = cv.first_region; r < cv.first_region + cv.region_count; ++r)
            for (uint32_t k = 0; k < cs.regions[r].conv_count; ++k)
                where.push_back({int(cv.pair), int(r), cs.regions[r].first_conv + k});
    Rng rng(seed);
    int printed = 0;
    for (int n = 0; n < kInputs; ++n) {
        const Where w = where[size_t(rng.below(int(where.size())))];
        const curve::ParamRegion& pr = cs.regions[size_t(w.region)];
        const curve::ConvergenceRegion& cr = cs.conv[w.conv];
        Input in;
        in.scene = name;
        in.pair = w.pair;
        in.var = pr.var;
        in.fscale = fscale;
        // I: about the start's parameter, or a sub-interval of the
        // convergence region (1e-6 of it to all of it), or all of it, or the
        // whole parameterization region.
        const int ik = rng.below(16);
        if (ik >= 12) {
            // Centred on the start point's parameter (the region's middle,
            // where the bake computed it): F is at rounding level there, so
            // these steps test the rounding of every bound. Widths down to 0.
            const double mid = 0.5 * cr.lo + 0.5 * cr.hi;
            const double half =
                ik == 15 ? 0.0 : 0.5 * (cr.hi - cr.lo) * std::pow(10.0, -16 * rng.unit());
            in.I = Interval(std::max(cr.lo, mid - half), std::min(cr.hi, mid + half));
            in.kind = "I about the start's parameter";
            ++out.centred;
        } else if (ik == 0) {
            in.I = Interval(pr.lo, pr.hi);
            in.kind = "I = param region";
        } else if (ik <= 3) {
            in.I = Interval(cr.lo, cr.hi);
            in.kind = "I = conv region";
        } else {
            const double len = (cr.hi - cr.lo) * std::pow(10.0, -6 * rng.unit());
            const double lo = std::min(cr.lo + (cr.hi - cr.lo - len) * rng.unit(), cr.hi);
            in.I = Interval(lo, std::min(lo + len, cr.hi));
            in.kind = "I = sub-interval";
        }
        // D: the start point, or a box about it (asymmetric, up to 1e-2).
        const bool point = rng.below(4) == 0;
        for (int j = 0; j < 3; ++j) {
            const double s = cr.start[j];
            if (point) {
                in.D[j] = Interval(s);
                continue;
            }
            const double r = std::pow(10.0, -2 - 10 * rng.unit());
            const double lo = rng.below(6) == 0 ? 0.0 : r * rng.unit();
            const double hi = rng.below(6) == 0 ? 0.0 : r * rng.unit();
            in.D[j] = Interval(s - lo, s + hi);
        }
        in.kind += point ? ", D = start point" : ", D = box about the start";
        if (point) {
            Exact chain_ex(*run->model, run->module.pairs[size_t(in.pair)], in.var, fscale);
            check_chain(*run, chain_ex, in, rng, out);
        }
        out.point_D += point;
        ++out.inputs;
        Exact ex(*run->model, run->module.pairs[size_t(in.pair)], in.var, fscale);
        // The step, then (half of the time) the chain of Newton images that
        // prove() walks, up to 3 more steps.
        const int chain = rng.below(2) ? rng.below(4) : 0;
        for (int k = 0; k <= chain; ++k) {
            const bake::KantorovichStep st =
                bake::kantorovich_step(run->module.kernels, in.pair, in.var, in.I, in.D, fscale);
            ++out.steps;
            out.chained += k > 0;
            if (!st.regular) break;
            ++out.regular;
            out.anisotropic += *std::max_element(st.scale.begin(), st.scale.end()) >=
                               8 * *std::min_element(st.scale.begin(), st.scale.end());
            const Values v = sample(ex, in, st, rng.g());
            const Verdict verdict = judge(st, v);
            for (int c = 0; c < kClaims; ++c) {
                out.checked[c] += verdict.checked[c];
                out.violated[c] += verdict.violated[c];
                out.in_margin[c] += verdict.in_margin[c];
                if (verdict.violated[c] && printed++ < 10)
                    ADD_FAILURE() << "soundness violation: " << kClaimName[c] << " ("
                                  << verdict.violated[c] << " of " << verdict.checked[c]
                                  << " samples) for " << in.describe() << " (chain step " << k
                                  << "; Fn " << fmt(st.Fn) << ", beta " << fmt(st.beta) << ", M "
                                  << fmt(st.M) << ", K " << fmt(st.K) << ", image " << fmt(st.image)
                                  << ", P0 " << fmt(st.P0) << "): " << verdict.first[c];
            }
            if (verdict.checked[kFn]) {
                out.fn_ratio.push_back(verdict.fn_ratio);
                out.beta_ratio.push_back(verdict.beta_ratio);
            }
            if (verdict.checked[kLip] + verdict.checked[kLipD])
                out.lip_ratio.push_back(verdict.lip_ratio);
            // The negative controls, on the same exact values.
            for (int m = 0; m < kMutations; ++m)
                out.caught[m] += caught_by(judge(mutate(st, Mutation(m)), v), Mutation(m));
            if (st.beta < 1.5 && verdict.checked[kBeta]) {
                ++out.beta_small;
                out.beta_small_caught += judge(mutate(st, kHalfBeta), v).violated[kBeta] > 0;
            }
            if (!std::isfinite(st.K)) break;
            in.D = st.image;
            in.kind += k == 0 ? ", then its Newton images" : "";
        }
    }
    return out;
}

// bake::sloped_start against MPFR: for convergence regions of real bakes,
// with the start slope set to the curve's tangent at the start (in
// binary32, as the bake stores it) and I the region or a random part of
// it, every sampled c in I has the run time's start x0(c) (curve::start_at,
// in double) inside D0 and |F_i(c, x0(c))| <= F_bound[i], F exact (192-bit
// MPFR) and scaled as the bake scales it. Negative control: F_bound / 4
// must fail on some inputs of every scene, so the bound is not vacuous.
TEST(BakeKantorovich, SlopedStartBoundsHoldAgainstMpfr) {
    uint64_t seed = 20261212;
    for (const char* name : {"spheres", "cylinders", "torus_box", "sphere_cylinder", "groove"}) {
        std::unique_ptr<SceneRun> run = bake_scene(name);
        ASSERT_TRUE(run) << name;
        ASSERT_FALSE(run->result.objects.empty()) << name;
        const curve::CurveSet& cs = run->result.objects[0].curves;
        ASSERT_FALSE(cs.conv.empty()) << name;
        const double fscale = std::ldexp(1.0, -std::ilogb(cs.scale));
        Rng rng(seed++);
        long inputs = 0, proven = 0, samples = 0, violated = 0, quarter_caught = 0;
        double worst = 0; // largest sampled |F_i| / F_bound[i]
        std::string first;
        for (const curve::Curve& cv : cs.curves)
            for (uint32_t r = cv.first_region; r < cv.first_region + cv.region_count; ++r) {
                const curve::ParamRegion& pr = cs.regions[r];
                Exact ex(*run->model, run->module.pairs[cv.pair], pr.var, fscale);
                for (uint32_t k = pr.first_conv; k < pr.first_conv + pr.conv_count; ++k) {
                    curve::ConvergenceRegion cr = cs.conv[k];
                    const double m = 0.5 * cr.lo + 0.5 * cr.hi;
                    if (!ex.tangent(m, {cr.start[0], cr.start[1], cr.start[2]}, cr.slope)) continue;
                    for (int rep = 0; rep < 4; ++rep) {
                        Interval I(cr.lo, cr.hi);
                        if (rep > 0) {
                            const double len = (cr.hi - cr.lo) * std::pow(10.0, -4 * rng.unit());
                            const double lo =
                                std::min(cr.lo + (cr.hi - cr.lo - len) * rng.unit(), cr.hi);
                            I = Interval(lo, std::min(lo + len, cr.hi));
                        }
                        ++inputs;
                        const bake::SlopedStart st =
                            bake::sloped_start(run->module.kernels, int(cv.pair), pr.var, I, cr.lo,
                                               cr.hi, cr.start, cr.slope, fscale);
                        if (!st.ok) continue;
                        ++proven;
                        bool caught = false;
                        for (int q = 0; q < 16; ++q) {
                            const double c = rng.in(I);
                            double x0[3];
                            curve::start_at(cr, c, x0);
                            const std::string at = std::string(name) + " region " +
                                                   std::to_string(k) + " c = " + fmt(c);
                            for (int n = 0; n < 3; ++n)
                                if (!(x0[n] >= st.D0[n].lo && x0[n] <= st.D0[n].hi)) {
                                    if (violated++ == 0) first = "x0 outside D0 at " + at;
                                }
                            RVec F;
                            RMat A;
                            ex.at(c, {x0[0], x0[1], x0[2]}, F, A);
                            ++samples;
                            for (int i = 0; i < 3; ++i) {
                                const Real f = abs(F[i]);
                                if (!le(f, Real(st.F_bound[i]))) {
                                    if (violated++ == 0)
                                        first = "|F_" + std::to_string(i) + "| = " + fmt(f) +
                                                " > F_bound = " + fmt(st.F_bound[i]) + " at " + at;
                                }
                                if (!le(f, Real(0.25 * st.F_bound[i]))) caught = true;
                                if (st.F_bound[i] > 0)
                                    worst = std::max(worst, f.to_double() / st.F_bound[i]);
                            }
                        }
                        quarter_caught += caught;
                    }
                }
            }
        std::printf("[ sloped ] %s: %ld inputs, %ld bounded, %ld samples, %ld violations; "
                    "F_bound / 4 caught on %ld; largest |F| / F_bound %.3g\n",
                    name, inputs, proven, samples, violated, quarter_caught, worst);
        EXPECT_GT(proven, 0) << name;
        EXPECT_EQ(violated, 0) << name << ": " << first;
        EXPECT_GT(quarter_caught, 0) << name << ": F_bound / 4 never failed";
    }
}

TEST(BakeKantorovich, StepBoundsHoldAgainstMpfr) {
    // groove: a thin torus against a coaxial cylinder, where the proof's
    // column scales differ most (the tube's columns against the angles').
    const char* scenes[] = {"spheres", "cylinders", "torus_box", "sphere_cylinder", "groove"};
    uint64_t seed = 20240607;
    std::array<long, kMutations> ulp_caught{};
    for (const char* name : scenes) {
        const auto t0 = std::chrono::steady_clock::now();
        const SceneCounts c = check_scene(name, seed++);
        const double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ASSERT_GT(c.regular, 0) << name << ": no regular step to check";
        std::printf("[ kantorovich ] %s: %ld inputs (%ld with D a point, %ld with I about the "
                    "start's parameter), %ld steps (%ld of them on Newton images), %ld regular; "
                    "%.2f s with the bake (%.2f s); %ld with column scales 8 or more apart\n",
                    name, c.inputs, c.point_D, c.centred, c.steps, c.chained, c.regular, secs,
                    c.bake_s, c.anisotropic);
        std::string line;
        for (int k = 0; k < kClaims; ++k)
            line += std::string(k ? ", " : "") + kClaimName[k] + " " +
                    std::to_string(c.violated[k]) + "/" + std::to_string(c.checked[k]);
        std::printf("[ kantorovich ]   violations/samples: %s\n", line.c_str());
        line.clear();
        for (int k = 0; k < kClaims; ++k)
            line +=
                std::string(k ? ", " : "") + kClaimName[k] + " " + std::to_string(c.in_margin[k]);
        std::printf("[ kantorovich ]   held only within the margin: %s\n", line.c_str());
        std::printf("[ kantorovich ]   tightness (largest sample / bound, median and max over "
                    "steps): Fn %.3g %.3g, beta %.3g %.3g, M %.3g %.3g\n",
                    median(c.fn_ratio), maximum(c.fn_ratio), median(c.beta_ratio),
                    maximum(c.beta_ratio), median(c.lip_ratio), maximum(c.lip_ratio));
        line.clear();
        for (int m = 0; m < kMutations; ++m)
            line += std::string(m ? ", " : "") + kMutationName[m] + " " +
                    std::to_string(c.caught[m]) + "/" + std::to_string(c.regular);
        std::printf("[ kantorovich ]   negative controls caught (steps): %s; beta / 2 with "
                    "beta < 3/2: %ld/%ld\n",
                    line.c_str(), c.beta_small_caught, c.beta_small);
        std::printf("[ kantorovich ]   chained form: %ld steps, %ld iterates judged, %ld "
                    "violations; Fn / 2^20 caught on %ld steps\n",
                    c.chain_steps, c.chain_samples, c.chain_violated, c.chain_caught);
        EXPECT_EQ(c.chain_violated, 0) << name << ": chained step violated: " << c.chain_first;
        EXPECT_GT(c.chain_steps, 20) << name << ": too few chained steps to judge";
        EXPECT_GE(c.chain_caught, c.chain_steps / 4)
            << name << ": the broken chained Fn was caught on only " << c.chain_caught << " of "
            << c.chain_steps << " steps";
        for (int k = 0; k < kClaims; ++k)
            EXPECT_EQ(c.violated[k], 0) << name << ": " << kClaimName[k] << " violated";
        // Every claim was exercised.
        for (Claim k : {kFn, kImage, kBall, kBeta, kLip, kLipD, kK})
            EXPECT_GT(c.checked[k], 0) << name << ": " << kClaimName[k] << " never checked";
        // The checker is not vacuous: beta / 2 is provably wrong on every
        // step with beta < 3/2 (see the header), and the other broken bounds
        // must be caught on a good share of the steps.
        EXPECT_GT(c.beta_small, c.regular / 2) << name;
        EXPECT_EQ(c.beta_small_caught, c.beta_small) << name << ": beta / 2 not always caught";
        for (int m = 0; m <= kQuarterM; ++m)
            EXPECT_GE(c.caught[m], c.regular / 4)
                << name << ": the broken step '" << kMutationName[m] << "' was caught on only "
                << c.caught[m] << " of " << c.regular << " steps";
        for (int m = kFnUlps; m < kMutations; ++m) ulp_caught[m] += c.caught[m];
    }
    // The margin hides no error of a few ulps: bounds that are a few ulps
    // too low are caught on some steps (where the bound is that tight).
    for (int m = kFnUlps; m < kMutations; ++m)
        EXPECT_GE(ulp_caught[m], 5) << "the broken step '" << kMutationName[m]
                                    << "' was caught on only " << ulp_caught[m] << " steps";
}

} // namespace
