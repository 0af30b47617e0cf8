// The bake (shapes/bake.hpp): certified intersection curves for the CSG
// pairs of an object. The stages follow the paper's section 4; what the
// paper leaves open is decided here, each decision with its reason:
//
//  - Condition 6 is tested as regularity of the interval matrix D_{-u_i}F
//    (ivla.hpp: ||I - C A|| < 1 with C the midpoint inverse). It implies the
//    paper's 0 not in Det over the box and rejects far fewer regular boxes.
//  - Boxes are split on the side with the largest 3D extent, width(u_j)
//    times the largest |dF/du_j| over the box: that is the side whose
//    halving shrinks F's enclosure most, which is what conditions 5 and 6
//    need (halving the widest parameter side wastes splits on an angle that
//    moves a point less than a short radius does). Split points are jittered
//    around the midpoint (deterministically) so that curves through
//    symmetric points (theta = pi/2, alpha = 0) do not run along box faces
//    and edges, where face searches never terminate.
//  - Face crossings are found by Krawczyk's operator with epsilon inflation,
//    which certifies a unique crossing in a box even where a variable enters
//    F linearly (its image is then a point, strictly inside the face).
//  - A box whose faces cannot be resolved, or whose crossing count is odd,
//    is split again and its children re-examined, within the box budget.
//  - Convergence regions (section 4.2): the paper's test asks the proven
//    Newton image to lie inside the parameterization boxes (inParamBox),
//    which fragments regions wherever one ends on a dependent variable's
//    face. Here uniqueness is proven instead by regularity of D_{-u_p}F over
//    S = hull(P0, G), where P0 is the Kantorovich box of the last image and G
//    a Krawczyk enclosure of the curve over the sub-interval (started from
//    the parameterization boxes). Regular D_{-u_p}F on the convex S makes
//    F(c, .) injective on S (mean value theorem), so the root Newton converges
//    to (it lies in P0) and the curve point g(c) (it lies in G) coincide.
//    When P0 is much wider than the curve, Krawczyk's operator on P0 (which
//    keeps every root in it) shrinks it first.
//  - The Newton images that the proof walks through are bounded twice: the
//    paper's D - h, and the mean value form N(m) + N_x (D - m) of the
//    Newton map, |N_x| <= beta M |h|, which shrinks by about K per step where
//    D - h grows by the width of h. After the first step F at the iterates
//    is also cut to the Taylor bound 1/2 |d2F| |h|^2 of the step before,
//    which is second order where the interval value over a box of iterates
//    is first order. Without both, a start point far from part of its region
//    could only be proven over pieces 2^-16 of the region long.
//  - Scale: F is multiplied by 2^-e, with 2^e the object's size rounded to a
//    power of two, which is exact; every tolerance is then relative to the
//    object's size.
#include "shapes/bake.hpp"

#include <algorithm>
#include <bit>
#include <cfenv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "ivla.hpp"
#include "shapes/curve_eval.hpp"

namespace shapes::bake {

// A step of the convergence proof (below, beside kantorovich_step), without
// a RoundingGuard of its own: callers hold one.
KantorovichStep step_impl(const Kernels& kernels, int pair, int var, Interval I,
                          const std::array<Interval, 3>& D, double fscale,
                          const std::array<double, 3>* F_bound);

namespace {

using namespace detail;
using Box = std::array<Interval, 4>;
using Clock = std::chrono::steady_clock;

// Round-to-nearest for the point kernels and point Newton steps, inside code
// that holds a guard: switched as the libm windows of shapes/interval.hpp
// switch (on x86-64 only MXCSR, several times cheaper than fesetround), and
// only when the mode is upward. Every function that opens one is kept out of
// line, so that its callers' upward-rounded interval operations cannot move
// into the scope (GCC does not order floating-point arithmetic against mode
// switches, PR 34678); what runs inside is point arithmetic whose results are
// proven or only steer the search.
class NearestScope {
  public:
    NearestScope() : switched_(shapes::detail::rounding_mode() == FE_UPWARD) {
        if (switched_) shapes::detail::libm_window_open();
    }
    ~NearestScope() {
        if (switched_) shapes::detail::libm_window_close();
    }
    NearestScope(const NearestScope&) = delete;
    NearestScope& operator=(const NearestScope&) = delete;

  private:
    bool switched_;
};

// A patch's point, round to nearest.
[[gnu::noinline]] void point_eval(const Module& m, int patch, double u, double v, double P[3]) {
    NearestScope nearest;
    m.kernels.patch_eval(patch, u, v, P);
}

// SHAPES_BAKE_DEBUG=1 in the environment traces failures on stderr; 2 adds
// every proof step, 3 crossing refinement, 4 deep splits, 5 every 5000th
// box, 6 every pair's time and box count and every run's proof time, 7 every
// accepted box, 8 the split planes kept off the curve (split_away).
bool debugging() {
    static const bool on = std::getenv("SHAPES_BAKE_DEBUG") != nullptr;
    return on;
}
void trace_box(const char* what, int pair, const std::array<Interval, 4>& b,
               const char* extra = "") {
    if (!debugging()) return;
    std::fprintf(
        stderr,
        "bake: pair %d %s u0=[%.17g,%.17g] u1=[%.17g,%.17g] u2=[%.17g,%.17g] u3=[%.17g,%.17g] %s\n",
        pair, what, b[0].lo, b[0].hi, b[1].lo, b[1].hi, b[2].lo, b[2].hi, b[3].lo, b[3].hi, extra);
}

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A deterministic jitter in [-1, 1] from a box's bits: split points move off
// symmetric values without making the bake irreproducible.
double jitter(const Box& b, uint64_t salt) {
    uint64_t h = 0x9e3779b97f4a7c15ull ^ salt;
    for (const Interval& x : b) {
        uint64_t v;
        std::memcpy(&v, &x.lo, 8);
        h = (h ^ v) * 0xff51afd7ed558ccdull;
        h ^= h >> 33;
    }
    return double(h >> 11) * 0x1p-53 * 2.0 - 1.0;
}

double split_point(Interval x, double j) {
    const double m = x.lo + (x.hi - x.lo) * (0.5 + 0.125 * j);
    return std::clamp(m, x.lo, x.hi);
}

// ---------------------------------------------------------------- per pair

struct Crossing {
    int var = 0;                   // the face's variable
    double value = 0;              // its value there (exact)
    Box box{};                     // certified to hold exactly one curve point
    uint8_t faces = 0;             // the box faces it lies on: bit 2 * var + (0 lo, 1 hi)
    std::array<double, 4> point{}; // the root, polished by point Newton inside `box`
    int node = -1;                 // merged crossing (after linking)
};

struct AcceptedBox {
    Box box{};
    uint8_t mask = 0; // regular variables (condition 6)
    std::vector<Crossing> crossings;
    int depth = 0; // splits from the seed
};

// One arc of the curve inside one box, from crossing c0 to crossing c1 of it.
struct Arc {
    int box = 0, c0 = 0, c1 = 0;
};

// A piece: a chain of arcs of one pair, in order; closed if it is a cycle.
struct Piece {
    int pair = 0;
    std::vector<Arc> arcs;
    bool closed = false;
    // For open pieces: the 3D points (scaled) and the patch edge of each end.
    std::array<std::array<double, 3>, 2> end_point{};
    std::array<int, 2> end_edges{0, 0};  // edge_mask of each end (0: not on a patch edge)
    std::array<int, 2> link{-1, -1};     // linked piece at each end
    std::array<int, 2> link_end{-1, -1}; // which end of it
    bool reversed = false;
    std::vector<AcceptedBox>* boxes = nullptr;
};

struct PairWork {
    int k = 0;
    std::vector<AcceptedBox> boxes;
    std::vector<Piece> pieces;
    bool failed = false;
};

class PairBaker {
  public:
    PairBaker(const Module& m, const Options& o, int k, double fscale, Stats& st,
              std::vector<Diagnostic>& diags)
        : m_(m), o_(o), k_(k), fscale_(fscale), st_(st), diags_(diags) {
        const PairDesc& p = m.pairs[k];
        const PatchDesc& a = m.patches[p.a];
        const PatchDesc& b = m.patches[p.b];
        for (int i = 0; i < 2; ++i) {
            domain_[i] = Interval(a.lo[i], a.hi[i]);
            domain_[2 + i] = Interval(b.lo[i], b.hi[i]);
            periodic_[i] = a.periodic[i];
            periodic_[2 + i] = b.periodic[i];
        }
        start_stage();
    }
    // Each stage of a pair has its own time budget (pair_time_limit_s): the
    // convergence stage runs after every pair's curves are linked.
    void start_stage() {
        deadline_ = Clock::now() +
                    std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                        o_.pair_time_limit_s > 0 ? o_.pair_time_limit_s : 1e9));
    }

    const Box& domain() const { return domain_; }
    bool periodic(int j) const { return periodic_[j]; }

    void FJ(const Box& b, Interval F[3], Interval J[3][4]) const {
        m_.kernels.pair_FJ_iv(k_, b.data(), F, J);
        for (int i = 0; i < 3; ++i) {
            F[i] = scaled(F[i]);
            for (int j = 0; j < 4; ++j) J[i][j] = scaled(J[i][j]);
        }
    }
    void F(const Box& b, Interval F[3]) const {
        m_.kernels.pair_F_iv(k_, b.data(), F);
        for (int i = 0; i < 3; ++i) F[i] = scaled(F[i]);
    }
    void D2(const Box& b, Interval H[3][4][4]) const {
        m_.kernels.pair_D2_iv(k_, b.data(), H);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 4; ++j)
                for (int l = 0; l < 4; ++l) H[i][j][l] = scaled(H[i][j][l]);
    }
    // Point F and J (scaled), round to nearest.
    [[gnu::noinline]] void FJ_point(const double u[4], double F[3], double J[3][4]) const {
        NearestScope nearest;
        m_.kernels.pair_FJ(k_, u, F, J);
        for (int i = 0; i < 3; ++i) {
            F[i] *= fscale_;
            for (int j = 0; j < 4; ++j) J[i][j] *= fscale_;
        }
    }
    // J over b tightened by its mean value form J(m) + H(b) (b - m), H the
    // second derivatives over b (m the centre): second order in b's width,
    // where the natural enclosure is first order with a large constant (a
    // cubic's Bernstein terms each carry their control value's magnitude, so
    // a nearly flat face's slope is enclosed as if it were steep). Both
    // enclose J over b, so their intersection does. True when it changed J.
    bool tighten_J(const Box& b, Interval J[3][4]) const {
        Box m = b;
        for (int j = 0; j < 4; ++j) m[j] = Interval(mid(b[j]));
        Interval Fm[3], Jm[3][4], H[3][4][4];
        FJ(m, Fm, Jm);
        D2(b, H);
        bool tighter = false;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 4; ++j) {
                Interval c = Jm[i][j];
                for (int l = 0; l < 4; ++l) c += H[i][j][l] * (b[l] - m[l]);
                const Interval x = intersect(c, J[i][j]);
                if (is_nan(c) || is_nan(x)) continue;
                tighter |= x.lo > J[i][j].lo || x.hi < J[i][j].hi;
                J[i][j] = x;
            }
        return tighter;
    }
    bool timed_out() const { return Clock::now() > deadline_; }
    // Under the caller's RoundingGuard.
    KantorovichStep kantorovich(int var, Interval I, const std::array<Interval, 3>& D) const {
        return step_impl(m_.kernels, k_, var, I, D, fscale_, nullptr);
    }
    KantorovichStep kantorovich(int var, Interval I, const KantorovichStep& prev) const {
        return step_impl(m_.kernels, k_, var, I, prev.image, fscale_, &prev.F_next);
    }

    // Stages 2 and 3; false when the pair ended in a diagnostic.
    bool curves(const std::vector<Box>& seeds, PairWork& work);

    void diagnose(const Box& b, std::string condition, std::string advice) {
        Diagnostic d;
        d.pair = k_;
        d.patch_a = m_.patches[m_.pairs[k_].a].name;
        d.patch_b = m_.patches[m_.pairs[k_].b].name;
        d.box = b;
        d.condition = std::move(condition);
        d.advice = std::move(advice);
        pending_.push_back(std::move(d));
    }
    // Attempts: a failure of the face searches or of linking may come from
    // where the split planes fell (a curve tangent to a face); the pair is
    // then baked again with other split points. Diagnostics of an attempt
    // are kept back until it is known to be the last one.
    void start_attempt(uint64_t salt) {
        salt_ = salt;
        retryable_ = false;
        parallel_ = 0;
        pending_.clear();
    }
    void mark_retryable() { retryable_ = true; }
    void forbid(int var, double lo, double hi) { bands_.push_back({var, lo, hi}); }
    bool retryable() const { return retryable_; }
    void flush() {
        for (auto& d : pending_) diags_.push_back(std::move(d));
        pending_.clear();
    }
    // Names why a box did not resolve, from the geometry at its centre.
    void diagnose_unresolved(const Box& hull, const std::vector<Box>& boxes, const char* budget);

  private:
    // Exact for a power of two unless the product is subnormal; the lower
    // bound is then rounded down (FE_UPWARD is in force).
    Interval scaled(Interval x) const { return {-((-x.lo) * fscale_), x.hi * fscale_}; }
    uint8_t regular_mask(const Interval J[3][4]) const;
    // Point F and J at a box's centre and the curve's tangent there, taken
    // once per box for the split heuristics.
    struct Probe {
        double u[4], F[3], J[3][4];
        std::array<double, 4> t;
        // The least-norm Newton step from the centre, -J^T (J J^T)^-1 F,
        // stays inside the box: the curve is likely near or in it.
        bool near = false;
    };
    [[gnu::noinline]] Probe probe(const Box& b) const;
    int split_dim(const Box& b, const Interval J[3][4], const Probe* along_curve) const;
    bool subdivide(std::vector<std::pair<Box, int>> stack, std::vector<AcceptedBox>& out,
                   std::vector<Box>& unresolved, uint64_t& visited, int& max_depth);
    bool face_search(const Box& b, const Box& region, int j, int side, std::vector<Crossing>& out);

  public:
    struct Contracted {
        bool done = false, empty = false;
        Vec3 X{};
    };
    Contracted contract(int p, Interval Ib, const Box& bx, int max_steps = 40) const;
    static Box with_dependent(int p, Interval Ip, const Vec3& dep) {
        Box b;
        b[p] = Ip;
        for (int i = 0, n = 0; i < 4; ++i)
            if (i != p) b[i] = dep[n++];
        return b;
    }
    std::array<double, 4> tangent(const Box& x) const;
    [[gnu::noinline]] std::array<double, 4> polish(const Box& y, int j) const;
    int enters(const Crossing& c) const;

  private:
    bool krawczyk_face(const Box& x, int j, Vec3& K, bool& inside, bool& empty) const;

    const Module& m_;
    const Options& o_;
    int k_;
    double fscale_;
    Stats& st_;
    std::vector<Diagnostic>& diags_;
    Box domain_{};
    std::array<bool, 4> periodic_{};
    Clock::time_point deadline_;
    uint64_t salt_ = 0;
    bool retryable_ = false;
    // Split planes that made a face search fail (a plane almost tangent to
    // the curve, at an extremum of one of its coordinates): later attempts
    // keep their planes out of these bands.
    struct Band {
        int var;
        double lo, hi;
    };
    std::vector<Band> bands_;
    uint64_t parallel_ = 0; // boxes seen with parallel normals at their centre
    double split_at(const Box& b, int d, uint64_t salt) const;
    [[gnu::noinline]] double split_away(const Box& b, int d, uint64_t salt, const Probe& pr) const;
    std::vector<Diagnostic> pending_;
};

// A split across a variable the curve hardly moves in (an arc of constant
// radius on a revolved face: the profile parameter is nearly constant along
// it, and a B-spline arc wiggles about that value) puts a face nearly
// parallel to the curve wherever the plane falls within the curve's range of
// that variable, and the curve then crosses it back and forth at shallow
// angles, where the face search fails. The split then goes outside that
// range: point Newton on the variable the curve moves in most, at five of
// its values across the box, gives the curve's range [a, b] in u_d; the
// plane goes in the middle of the roomier side beyond [a, b] widened by 0.15
// of the box's width. Elsewhere (the curve moves in u_d, Newton finds no
// curve point near the box, or there is no room), split_at.
double PairBaker::split_away(const Box& b, int d, uint64_t salt, const Probe& pr) const {
    const double fallback = split_at(b, d, salt);
    double u[4];
    for (int i = 0; i < 4; ++i) u[i] = pr.u[i];
    double F[3], J[3][4];
    double g[4];
    for (int j = 0; j < 4; ++j)
        g[j] = std::fabs(pr.J[0][j]) + std::fabs(pr.J[1][j]) + std::fabs(pr.J[2][j]);
    const std::array<double, 4>& t = pr.t;
    double most = 0;
    int p = 0;
    for (int j = 0; j < 4; ++j)
        if (std::fabs(t[j]) * g[j] > most) most = std::fabs(t[j]) * g[j], p = j;
    if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '8')
        std::fprintf(stderr, "split_away d %d [%.17g, %.17g] p %d ratio %g fallback %.17g\n", d,
                     b[d].lo, b[d].hi, p, std::fabs(t[d]) * g[d] / most, fallback);
    if (!(most > 0) || !std::isfinite(most) || p == d) return fallback;
    if (std::fabs(t[d]) * g[d] > 0.1 * most) return fallback;
    int free[3], n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != p) free[n++] = i;
    const double wp = b[p].hi - b[p].lo;
    double a = INFINITY, z = -INFINITY;
    // A curve point near the box will do, inside it or not: the curve's
    // u_d hardly changes along it (that is the case at hand), so Newton
    // only has to converge, to a point within a box width of the box.
    for (double at : {0.5, 0.1, 0.9, 0.3, 0.7}) {
        u[p] = b[p].lo + at * wp;
        bool near = true, converged = false;
        for (int it = 0; it < 10 && near && !converged; ++it) {
            FJ_point(u, F, J);
            NearestScope nearest;
            double h[3];
            curve::cramer3(J[0][free[0]], J[0][free[1]], J[0][free[2]], J[1][free[0]],
                           J[1][free[1]], J[1][free[2]], J[2][free[0]], J[2][free[1]],
                           J[2][free[2]], F[0], F[1], F[2], h[0], h[1], h[2]);
            if (!std::isfinite(h[0] + h[1] + h[2])) return fallback;
            converged = true;
            for (int i = 0; i < 3; ++i) {
                const int v = free[i];
                u[v] -= h[i];
                converged &= std::fabs(h[i]) <= 1e-9 * (b[v].hi - b[v].lo);
                near &=
                    u[v] > b[v].lo - (b[v].hi - b[v].lo) && u[v] < b[v].hi + (b[v].hi - b[v].lo);
            }
        }
        if (!near || !converged) {
            for (int i = 0; i < 4; ++i) u[i] = mid(b[i]);
            continue;
        }
        a = std::fmin(a, u[d]);
        z = std::fmax(z, u[d]);
    }
    if (!(a <= z)) return fallback; // no curve point found near the box
    // The curve points found all lie beside the box in u_d: the box need not
    // hold the curve at all, and cutting it beside a curve it may not hold
    // only slows its exclusion.
    if (z < b[d].lo || a > b[d].hi) return fallback;
    const double w = b[d].hi - b[d].lo;
    const double lo_room = (a - 0.15 * w) - (b[d].lo + 0.1 * w);
    const double hi_room = (b[d].hi - 0.1 * w) - (z + 0.15 * w);
    if (lo_room > 0 && lo_room >= hi_room) return b[d].lo + 0.1 * w + 0.5 * lo_room;
    if (hi_room > 0) return z + 0.15 * w + 0.5 * hi_room;
    return fallback;
}

// Condition 6 for each variable. A box is accepted only with a regular
// variable in each domain, so when neither u0 nor u1 is regular, u2 and u3
// are not tested (the box is split whatever they give).
uint8_t PairBaker::regular_mask(const Interval J[3][4]) const {
    uint8_t mask = 0;
    for (int i = 0; i < 4; ++i) {
        if (i == 2 && !(mask & 3)) break;
        if (regularity(drop_column(J, i)).regular) mask |= uint8_t(1u << i);
    }
    return mask;
}

int PairBaker::split_dim(const Box& b, const Interval J[3][4], const Probe* along_curve) const {
    double g[4], t[4] = {1, 1, 1, 1};
    for (int j = 0; j < 4; ++j) {
        g[j] = 0;
        for (int i = 0; i < 3; ++i) g[j] = std::fmax(g[j], mag(J[i][j]));
    }
    if (along_curve && along_curve->near) {
        // How far the curve (if it is near) moves in each variable, in 3D
        // terms, relative to the most: |t_j| g_j / max_k |t_k| g_k.
        const std::array<double, 4>& tc = along_curve->t;
        double m = 0;
        for (int j = 0; j < 4; ++j) m = std::fmax(m, std::fabs(tc[j]) * g[j]);
        if (m > 0 && std::isfinite(m))
            for (int j = 0; j < 4; ++j) t[j] = std::fabs(tc[j]) * g[j] / m;
    }
    int best = 0, widest = 0;
    double best_s = -1, widest_e = -1;
    double e[4] = {0, 0, 0, 0};
    for (int j = 0; j < 4; ++j) {
        const double w = width(b[j]);
        if (!(w > 0)) continue;
        // An unbounded or NaN derivative: split that side first. A side
        // along which the curve hardly moves is split last: its faces would
        // be nearly parallel to the curve, where crossings are ill-conditioned.
        e[j] = std::isfinite(g[j]) ? w * std::fmax(g[j], 1e-300) : INFINITY;
        const double s = e[j] * (0.05 + t[j]);
        if (s > best_s) best_s = s, best = j;
        if (e[j] > widest_e) widest_e = e[j], widest = j;
    }
    // But not into slabs: a side 8 times longer (in 3D) than the chosen one
    // dominates F's enclosure and keeps conditions 5 and 6 from holding.
    if (widest_e > 8 * e[best]) return widest;
    return best;
}

// The jittered split point of side d, moved out of the forbidden bands when
// the box leaves room for that.
double PairBaker::split_at(const Box& b, int d, uint64_t salt) const {
    double s = split_point(b[d], jitter(b, salt));
    for (const Band& band : bands_) {
        if (band.var != d || s < band.lo || s > band.hi) continue;
        const double below = band.lo - (band.hi - band.lo) * 0.25;
        const double above = band.hi + (band.hi - band.lo) * 0.25;
        const double lo_room = below - b[d].lo, hi_room = b[d].hi - above;
        // Only where the box leaves a tenth of its width outside the band.
        const double need = 0.1 * (b[d].hi - b[d].lo);
        if (lo_room <= need && hi_room <= need) break;
        s = lo_room > hi_room ? b[d].lo + 0.5 * lo_room : above + 0.5 * hi_room;
    }
    if (!(s > b[d].lo && s < b[d].hi)) s = 0.5 * b[d].lo + 0.5 * b[d].hi;
    return s;
}

// Stage 2: conditions 5 and 6 over a stack of boxes.
bool PairBaker::subdivide(std::vector<std::pair<Box, int>> stack, std::vector<AcceptedBox>& out,
                          std::vector<Box>& unresolved, uint64_t& visited, int& max_depth) {
    RoundingGuard rounding;
    // Unresolved boxes at the depth limit beyond this many mean an area of
    // tangency or coincidence: stop at once rather than exhaust the budget.
    constexpr size_t unresolved_stop = 64;
    while (!stack.empty()) {
        auto [b, depth] = stack.back();
        stack.pop_back();
        ++visited;
        max_depth = std::max(max_depth, depth);

        if (visited > o_.max_boxes || timed_out() || unresolved.size() >= unresolved_stop) {
            unresolved.push_back(b);
            for (auto& s : stack) unresolved.push_back(s.first);
            return false;
        }
        Interval Fv[3], J[3][4];
        FJ(b, Fv, J);
        if (excludes_zero(Fv[0]) || excludes_zero(Fv[1]) || excludes_zero(Fv[2])) continue;
        // Condition 5 again with the mean value form F(m) + J (b - m), which
        // is much tighter than the natural enclosure on small boxes.
        {
            Box m = b;
            for (int j = 0; j < 4; ++j) m[j] = Interval(mid(b[j]));
            Interval Fm[3];
            F(m, Fm);
            bool out = false;
            for (int i = 0; i < 3 && !out; ++i) {
                Interval c = Fm[i];
                for (int j = 0; j < 4; ++j) c += J[i][j] * (b[j] - m[j]);
                out = excludes_zero(intersect(c, Fv[i])) || is_nan(intersect(c, Fv[i]));
                if (is_nan(c)) out = false; // no information
            }
            if (out) continue;
        }
        uint8_t mask = regular_mask(J);
        // Condition 6 again with the Jacobian in mean value form.
        if (!((mask & 3) && (mask & 12)) && tighten_J(b, J)) mask = regular_mask(J);
        if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '5' && visited % 5000 == 0) {
            char e[160];
            std::snprintf(e, sizeof e, "mask %d depth %d F [%g,%g] [%g,%g] [%g,%g]", mask, depth,
                          Fv[0].lo, Fv[0].hi, Fv[1].lo, Fv[1].hi, Fv[2].lo, Fv[2].hi);
            trace_box("sample", k_, b, e);
        }
        if ((mask & 3) && (mask & 12)) {
            // A box with no curve point at all is a false box: Krawczyk's
            // operator over the box (u_p over its range) keeps every root,
            // so an empty intersection discards it before any face search.
            const int p = std::countr_zero(unsigned(mask));
            const Regularity R = regularity(drop_column(J, p));
            Box m = b;
            Vec3 d;
            for (int j = 0, n = 0; j < 4; ++j)
                if (j != p) {
                    m[j] = Interval(mid(b[j]));
                    d[n++] = b[j] - m[j];
                }
            Interval Fm[3];
            F(m, Fm);
            const Vec3 CF = mul(R.C, Vec3{Fm[0], Fm[1], Fm[2]});
            const Vec3 Ed = mul(R.E, d);
            bool empty = false;
            for (int j = 0, n = 0; j < 4; ++j)
                if (j != p) {
                    const Interval K = m[j] - CF[n] + Ed[n];
                    if (K.hi < b[j].lo || K.lo > b[j].hi) empty = true;
                    ++n;
                }
            if (empty) {
                ++st_.false_boxes;
                continue;
            }
            if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '7') {
                char e[64];
                std::snprintf(e, sizeof e, "mask %d depth %d", mask, depth);
                trace_box("accepted", k_, b, e);
            }
            AcceptedBox a;
            a.box = b;
            a.mask = mask;
            a.depth = depth;
            out.push_back(std::move(a));
            continue;
        }
        // The resolution floor: a box whose 3D extent (sum of width times
        // the largest derivative, relative to the model's size) is below
        // 1e-10 and still not parameterizable is at a tangency, a coincident
        // area or a singular point; smaller boxes would not change that.
        // Without the floor a coincident area is split towards the depth
        // limit everywhere, and that takes exponentially long.
        double extent = 0;
        for (int j = 0; j < 4; ++j) {
            double g = 0;
            for (int i = 0; i < 3; ++i) g = std::fmax(g, mag(J[i][j]));
            extent += width(b[j]) * g;
        }
        // Surfaces that touch or coincide over an area: the normals at the
        // box's centre are parallel. Many such boxes end the pair at once.
        const Probe pr = probe(b);
        {
            const auto& Jp = pr.J;
            double na[3], nb[3];
            for (int i = 0; i < 3; ++i) {
                const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
                na[i] = Jp[i1][0] * Jp[i2][1] - Jp[i2][0] * Jp[i1][1];
                nb[i] = Jp[i1][2] * Jp[i2][3] - Jp[i2][2] * Jp[i1][3];
            }
            double c[3];
            for (int i = 0; i < 3; ++i) {
                const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
                c[i] = na[i1] * nb[i2] - na[i2] * nb[i1];
            }
            const double la = std::sqrt(na[0] * na[0] + na[1] * na[1] + na[2] * na[2]);
            const double lb = std::sqrt(nb[0] * nb[0] + nb[1] * nb[1] + nb[2] * nb[2]);
            const double lc = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
            if (la > 0 && lb > 0 && lc <= 1e-6 * la * lb && ++parallel_ > 256) {
                unresolved.push_back(b);
                for (auto& st : stack) unresolved.push_back(st.first);
                return false;
            }
        }
        if (depth >= o_.max_depth || extent < 1e-10) {
            if (debugging()) trace_box("depth limit", k_, b);
            unresolved.push_back(b);
            continue;
        }
        const int d = split_dim(b, J, &pr);
        const double s = split_away(b, d, salt_ * 7919 + uint64_t(depth), pr);
        if (debugging() && depth > 90 && std::getenv("SHAPES_BAKE_DEBUG")[0] == '4') {
            char e[64];
            std::snprintf(e, sizeof e, "split %d at %.17g depth %d", d, s, depth);
            trace_box("deep", k_, b, e);
        }
        Box lo = b, hi = b;
        lo[d].hi = s;
        hi[d].lo = s;
        stack.push_back({hi, depth + 1});
        stack.push_back({lo, depth + 1});
    }
    return unresolved.empty();
}

// Krawczyk's operator on box bx over the variables other than u_p (u_p over
// Ib), iterated while it contracts: every root of F in bx with u_p in Ib
// stays in X; empty when there is none.
PairBaker::Contracted PairBaker::contract(int p, Interval Ib, const Box& bx, int max_steps) const {
    Contracted out;
    out.done = true;
    Vec3& X = out.X;
    for (int j = 0, n = 0; j < 4; ++j)
        if (j != p) X[n++] = bx[j];
    bool& empty = out.empty;
    for (int it = 0; it < max_steps && !empty; ++it) {
        Interval Fv[3], J[3][4];
        FJ(with_dependent(p, Ib, X), Fv, J);
        if (excludes_zero(Fv[0]) || excludes_zero(Fv[1]) || excludes_zero(Fv[2])) {
            empty = true;
            break;
        }
        Regularity R = regularity(drop_column(J, p));
        if (!R.regular && tighten_J(with_dependent(p, Ib, X), J)) R = regularity(drop_column(J, p));
        if (!R.regular) break; // cannot be in an accepted box; keep X as is
        Vec3 m, d;
        for (int j = 0; j < 3; ++j) {
            m[j] = Interval(mid(X[j]));
            d[j] = X[j] - m[j];
        }
        Interval Fm[3];
        F(with_dependent(p, Ib, m), Fm);
        const Vec3 CF = mul(R.C, Vec3{Fm[0], Fm[1], Fm[2]});
        const Vec3 Ed = mul(R.E, d);
        double before = 0, after = 0;
        for (int j = 0; j < 3; ++j) {
            const Interval n = intersect(m[j] - CF[j] + Ed[j], X[j]);
            if (is_nan(n)) {
                empty = true;
                break;
            }
            before = std::fmax(before, width(X[j]));
            after = std::fmax(after, width(n));
            X[j] = n;
        }
        if (!(after < 0.98 * before)) break;
    }
    return out;
}

// One Krawczyk step on face box x (variable j fixed): K over the three free
// variables. inside: K lies in the interior of x (a unique root in x);
// empty: K misses x (no root).
bool PairBaker::krawczyk_face(const Box& x, int j, Vec3& K, bool& inside, bool& empty) const {
    Interval Fv[3], J[3][4];
    FJ(x, Fv, J);
    inside = empty = false;
    if (excludes_zero(Fv[0]) || excludes_zero(Fv[1]) || excludes_zero(Fv[2])) {
        empty = true;
        return true;
    }
    Regularity R = regularity(drop_column(J, j));
    if (!R.regular && tighten_J(x, J)) R = regularity(drop_column(J, j));
    if (!R.regular) {
        // Condition 5 in the mean value form F(m) + J (x - m), much tighter
        // than the natural enclosure on small boxes.
        Box xm = x;
        for (int i = 0; i < 4; ++i)
            if (i != j) xm[i] = Interval(mid(x[i]));
        Interval Fm[3];
        F(xm, Fm);
        for (int r = 0; r < 3; ++r) {
            Interval c = Fm[r];
            for (int i = 0; i < 4; ++i)
                if (i != j) c += J[r][i] * (x[i] - xm[i]);
            if (!is_nan(c) && excludes_zero(c)) {
                empty = true;
                return true;
            }
        }
        return false;
    }
    Box xm = x;
    int free[3], n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != j) free[n++] = i;
    Vec3 d;
    for (int i = 0; i < 3; ++i) {
        const double mi = mid(x[free[i]]);
        xm[free[i]] = Interval(mi);
        d[i] = x[free[i]] - Interval(mi);
    }
    Interval Fm[3];
    F(xm, Fm);
    const Vec3 CF = mul(R.C, Vec3{Fm[0], Fm[1], Fm[2]});
    const Vec3 Ed = mul(R.E, d);
    inside = true;
    for (int i = 0; i < 3; ++i) {
        K[i] = xm[free[i]] - CF[i] + Ed[i];
        if (is_nan(K[i])) return false;
        const Interval X = x[free[i]];
        if (K[i].hi < X.lo || K[i].lo > X.hi) empty = true;
        if (!(K[i].lo > X.lo && K[i].hi < X.hi)) inside = false;
    }
    if (empty) inside = false;
    return true;
}

// Stage 3, one face: every crossing of the curve with {u_j = c} on the face
// of box b, each certified unique in its own small box. The search runs over
// the face inflated by a hair (and each sub-box inflated by a little), so a
// crossing on an edge or corner of the face, or on a split line of the
// search, is still certified; crossings entirely outside the face are
// dropped, and those that straddle its border are marked as lying on the
// neighbouring faces too (`faces`). False when the face could not be
// resolved within the budget.
bool PairBaker::face_search(const Box& b, const Box& region, int j, int side,
                            std::vector<Crossing>& out) {
    int free[3], n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != j) free[n++] = i;
    const double c = side ? b[j].hi : b[j].lo;
    Box face = region;
    face[j] = Interval(c);
    for (int i = 0; i < 3; ++i) {
        const double d = 1e-9 * width(domain_[free[i]]);
        face[free[i]] = Interval(-(d - face[free[i]].lo), face[free[i]].hi + d);
    }
    std::vector<std::pair<Box, int>> stack{{face, 0}};
    int steps = 0;
    while (!stack.empty()) {
        auto [x0, depth] = stack.back();
        stack.pop_back();
        if (++steps > 65536 || timed_out()) {
            if (debugging())
                trace_box("face: steps", k_, x0,
                          j == 0   ? "j0"
                          : j == 1 ? "j1"
                          : j == 2 ? "j2"
                                   : "j3");
            return false;
        }
        Box x = x0;
        for (int i = 0; i < 3; ++i) {
            // A few ulps at least: a variable that enters F linearly has a
            // Krawczyk image about one ulp wide at its root, which a box
            // contracted to that width would never hold strictly inside.
            const double e = 0.02 * width(x[free[i]]) + 4 * mag(x[free[i]]) * 0x1p-52 + 1e-300;
            x[free[i]] = Interval(-(e - x[free[i]].lo), x[free[i]].hi + e);
        }
        Vec3 K;
        bool inside = false, empty = false;
        const bool ok = krawczyk_face(x, j, K, inside, empty);
        if (ok && empty) continue;
        if (ok && inside) {
            // Unique root in x, and it lies in K. Refine with epsilon
            // inflation: Y inflated, K(Y) strictly inside Y proves the root
            // (the same one: Y is inside x) lies in K(Y).
            Box y = x;
            for (int i = 0; i < 3; ++i) y[free[i]] = K[i];
            for (int it = 0; it < 40; ++it) {
                double w = 0;
                for (int i = 0; i < 3; ++i)
                    w = std::fmax(w, width(y[free[i]]) / std::fmax(1.0, width(domain_[free[i]])));
                if (w <= 1e-13) break;
                Box yi = y;
                for (int i = 0; i < 3; ++i) {
                    Interval& v = yi[free[i]];
                    const double e = 0.1 * width(v) + 4 * std::fabs(mid(v)) * 0x1p-52 + 1e-300;
                    v = intersect(Interval(-(e - v.lo), v.hi + e), x[free[i]]);
                }
                Vec3 K2;
                bool in2 = false, em2 = false;
                if (!krawczyk_face(yi, j, K2, in2, em2) || !in2) break;
                double before = 0, after = 0;
                for (int i = 0; i < 3; ++i) {
                    before = std::fmax(before, width(y[free[i]]));
                    after = std::fmax(after, width(K2[i]));
                }
                for (int i = 0; i < 3; ++i) y[free[i]] = K2[i];
                if (!(after < 0.7 * before)) break;
            }
            Crossing cr;
            cr.var = j;
            cr.value = c;
            cr.box = y;
            cr.point = polish(y, j);
            // A tight box about the polished root, proven by Krawczyk (it is
            // inside x, so it holds the same unique root).
            {
                Box t = y;
                for (int i = 0; i < 3; ++i) {
                    const double v = cr.point[free[i]];
                    const double e = 1e-13 * std::fmax(1.0, width(domain_[free[i]])) +
                                     8 * std::fabs(v) * 0x1p-52;
                    t[free[i]] = Interval(-(e - v), v + e);
                }
                Vec3 Kt;
                bool in_t = false, em_t = false;
                bool valid = true;
                for (int i = 0; i < 3; ++i) valid &= !is_nan(t[free[i]]);
                bool kok = valid && krawczyk_face(t, j, Kt, in_t, em_t);
                // t need not lie in x; K(t) inside x puts t's unique root in
                // x, where the root is unique too: the same root.
                for (int i = 0; kok && i < 3; ++i)
                    kok = Kt[i].lo >= x[free[i]].lo && Kt[i].hi <= x[free[i]].hi;
                if (kok && in_t) {
                    for (int i = 0; i < 3; ++i) cr.box[free[i]] = Kt[i];
                    y = cr.box;
                } else if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '3') {
                    std::fprintf(stderr, "bake: tight box failed valid %d kok %d empty %d\n",
                                 int(valid), int(kok), int(em_t));
                    if (kok)
                        for (int i = 0; i < 3; ++i)
                            std::fprintf(stderr, "   free %d t [%.17g, %.17g] K [%.17g, %.17g]\n",
                                         free[i], t[free[i]].lo, t[free[i]].hi, Kt[i].lo, Kt[i].hi);
                }
            }
            cr.faces = uint8_t(1u << (2 * j + side));
            if (debugging()) {
                double w = 0;
                for (int i = 0; i < 3; ++i) w = std::fmax(w, width(cr.box[free[i]]));
                if (w > 1e-9) trace_box("wide crossing", k_, cr.box);
            }
            bool outside = false;
            for (int i = 0; i < 3; ++i) {
                const int v = free[i];
                const Interval yv = y[v], bv = b[v];
                if (yv.hi < bv.lo || yv.lo > bv.hi) outside = true;
                if (yv.lo <= bv.lo) cr.faces |= uint8_t(1u << (2 * v));
                if (yv.hi >= bv.hi) cr.faces |= uint8_t(1u << (2 * v + 1));
            }
            if (!outside) out.push_back(cr);
            continue;
        }
        // Contract if that helps, else split.
        if (ok) {
            bool contracted = false;
            Box y = x0;
            for (int i = 0; i < 3; ++i) {
                const Interval v = intersect(K[i], x0[free[i]]);
                if (is_nan(v)) {
                    contracted = false;
                    break;
                }
                if (width(v) < 0.5 * width(x0[free[i]])) contracted = true;
                y[free[i]] = v;
            }
            bool degenerate = false;
            for (int i = 0; i < 3; ++i) degenerate |= !(width(y[free[i]]) > 0);
            if (contracted && !degenerate) {
                if (depth + 1 > o_.max_face_depth * 2) return false;
                stack.push_back({y, depth + 1});
                continue;
            }
        }
        if (depth >= o_.max_face_depth) {
            if (debugging()) {
                char e[64];
                std::snprintf(e, sizeof e, "j%d ok=%d", j, int(ok));
                trace_box("face: depth", k_, x0, e);
            }
            return false;
        }
        Interval Fv[3], J[3][4];
        FJ(x0, Fv, J);
        int d = free[0];
        double best = -1;
        for (int i = 0; i < 3; ++i) {
            double g = 0;
            for (int r = 0; r < 3; ++r) g = std::fmax(g, mag(J[r][free[i]]));
            const double s = width(x0[free[i]]) * (std::isfinite(g) ? std::fmax(g, 1e-300) : 1e300);
            if (s > best) best = s, d = free[i];
        }
        const double s = split_point(x0[d], jitter(x0, salt_ * 7919 + 77 + uint64_t(depth)));
        Box lo = x0, hi = x0;
        lo[d].hi = s;
        hi[d].lo = s;
        stack.push_back({hi, depth + 1});
        stack.push_back({lo, depth + 1});
    }
    return true;
}

// The root certified in y (u_j fixed), to full precision: point Newton from
// the box's midpoint, kept only while it stays inside the box (the root is
// unique there, so a convergent iterate inside it is that root).
std::array<double, 4> PairBaker::polish(const Box& y, int j) const {
    std::array<double, 4> u, best;
    for (int i = 0; i < 4; ++i) u[i] = mid(y[i]);
    best = u;
    int free[3], n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != j) free[n++] = i;
    for (int it = 0; it < 8; ++it) {
        double F[3], J[3][4];
        FJ_point(u.data(), F, J);
        NearestScope nearest;
        double h[3];
        curve::cramer3(J[0][free[0]], J[0][free[1]], J[0][free[2]], J[1][free[0]], J[1][free[1]],
                       J[1][free[2]], J[2][free[0]], J[2][free[1]], J[2][free[2]], F[0], F[1], F[2],
                       h[0], h[1], h[2]);
        bool inside = true;
        for (int i = 0; i < 3; ++i) {
            u[free[i]] -= h[i];
            inside &= contains(y[free[i]], u[free[i]]);
        }
        if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '3')
            std::fprintf(stderr, "bake: polish it %d |F| %g h %g %g %g inside %d\n", it,
                         std::fabs(F[0]) + std::fabs(F[1]) + std::fabs(F[2]), h[0], h[1], h[2],
                         int(inside));
        if (!inside || !std::isfinite(h[0] + h[1] + h[2])) break;
        best = u;
    }
    return best;
}

// The curve's tangent at u: the null vector of the 3x4 Jacobian, t_k =
// (-1)^k det D_{-u_k}F (point arithmetic; only its signs are used, and only
// where they are clear).
std::array<double, 4> PairBaker::tangent(const Box& x) const {
    return probe(x).t;
}

PairBaker::Probe PairBaker::probe(const Box& x) const {
    Probe pr;
    double* u = pr.u;
    for (int i = 0; i < 4; ++i) u[i] = mid(x[i]);
    FJ_point(u, pr.F, pr.J);
    const auto& J = pr.J;
    NearestScope nearest;
    for (int k = 0; k < 4; ++k) {
        double m[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0, c = 0; j < 4; ++j)
                if (j != k) m[i][c++] = J[i][j];
        const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        pr.t[k] = (k % 2 ? -1.0 : 1.0) * det;
    }
    double JJ[3][3];
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
            JJ[i][k] = 0;
            for (int j = 0; j < 4; ++j) JJ[i][k] += J[i][j] * J[k][j];
        }
    double y[3];
    curve::cramer3(JJ[0][0], JJ[0][1], JJ[0][2], JJ[1][0], JJ[1][1], JJ[1][2], JJ[2][0], JJ[2][1],
                   JJ[2][2], pr.F[0], pr.F[1], pr.F[2], y[0], y[1], y[2]);
    pr.near = std::isfinite(y[0] + y[1] + y[2]);
    for (int j = 0; j < 4 && pr.near; ++j) {
        const double step = J[0][j] * y[0] + J[1][j] * y[1] + J[2][j] * y[2];
        pr.near = std::fabs(step) <= 0.5 * (x[j].hi - x[j].lo);
    }
    return pr;
}

// A crossing on more than one face of a box (an edge or a corner) is an end
// of an arc in the box only if the curve enters the box there: one of +-t
// points inwards through every face it lies on. 1: enters, 0: only touches,
// -1: cannot tell (the tangent runs along a face).
int PairBaker::enters(const Crossing& c) const {
    const std::array<double, 4> t = tangent(c.box);
    const double tn = std::fabs(t[0]) + std::fabs(t[1]) + std::fabs(t[2]) + std::fabs(t[3]);
    bool plus = true, minus = true;
    for (int v = 0; v < 4; ++v)
        for (int side = 0; side < 2; ++side) {
            if (!(c.faces & (1u << (2 * v + side)))) continue;
            const double inward = side == 0 ? t[v] : -t[v];
            if (!(std::fabs(inward) > 1e-7 * tn)) return -1;
            plus &= inward > 0;
            minus &= inward < 0;
        }
    return (plus || minus) ? 1 : 0;
}

void PairBaker::diagnose_unresolved(const Box& hull, const std::vector<Box>& boxes,
                                    const char* budget) {
    auto cross = [](const double* a, const double* b, double* r) {
        r[0] = a[1] * b[2] - a[2] * b[1];
        r[1] = a[2] * b[0] - a[0] * b[2];
        r[2] = a[0] * b[1] - a[1] * b[0];
    };
    auto norm = [](const double* a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); };
    // The geometry at the centre and the corners of the first unresolved
    // boxes: the smallest |f_u x f_v| / (|f_u| |f_v|) of each patch (a pole
    // or collapsed edge where it is near 0), and the smallest angle between
    // the normals (a tangency).
    double sa = INFINITY, sb = INFINITY, angle = INFINITY;
    for (size_t q = 0; q < boxes.size() && q < 16; ++q)
        for (int corner = 0; corner <= 16; ++corner) {
            double u[4];
            for (int i = 0; i < 4; ++i)
                u[i] = corner == 16 ? mid(boxes[q][i])
                                    : ((corner >> i) & 1 ? boxes[q][i].hi : boxes[q][i].lo);
            double Fv[3], J[3][4];
            FJ_point(u, Fv, J);
            double ca[4][3];
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 3; ++i) ca[j][i] = J[i][j];
            double na[3], nb[3], nn[3];
            cross(ca[0], ca[1], na);
            cross(ca[2], ca[3], nb);
            cross(na, nb, nn);
            // |f_u x f_v| / max(|f_u|, |f_v|)^2: near 0 where the two
            // tangents are parallel or one of them vanishes (a pole).
            const double la = std::fmax(norm(ca[0]), norm(ca[1]));
            const double lb = std::fmax(norm(ca[2]), norm(ca[3]));
            const double xa = norm(na) / std::fmax(la * la, 1e-300);
            const double xb = norm(nb) / std::fmax(lb * lb, 1e-300);
            if (std::isfinite(xa)) sa = std::fmin(sa, xa);
            if (std::isfinite(xb)) sb = std::fmin(sb, xb);
            if (corner == 16) {
                const double an = norm(nn) / std::fmax(norm(na) * norm(nb), 1e-300);
                if (std::isfinite(an)) angle = std::fmin(angle, an);
            }
        }
    const PairDesc& p = m_.pairs[k_];
    const std::string A = m_.patches[p.a].name, B = m_.patches[p.b].name;
    if (sa < 1e-4 || sb < 1e-4) {
        const std::string which = sa < sb ? A : B;
        diagnose(hull, "singular parameterization",
                 "the intersection curve runs through a singular point of patch " + which +
                     " (a pole, or an edge collapsed to a point, such as a sphere's pole or a "
                     "revolved profile touching the axis); move or rotate the operand so the "
                     "curve misses that point, or build the surface without one (cubesphere, "
                     "the five-patch cylinder caps)");
    } else if (angle < 1e-3) {
        diagnose(hull, "tangency",
                 "the surfaces of " + A + " and " + B +
                     " touch tangentially or coincide here, so the curve is not isolated; move "
                     "or resize one operand so that they cross at an angle (or not at all)");
    } else {
        diagnose(hull, budget,
                 "the curve could not be isolated within the bake's limits (ill-conditioned "
                 "surfaces near each other); raise the limits (shapesc bake --max-depth, "
                 "--max-boxes, --time-limit) or separate the surfaces");
    }
}

bool PairBaker::curves(const std::vector<Box>& seeds, PairWork& work) {
    std::vector<std::pair<Box, int>> stack;
    for (const Box& s : seeds) stack.push_back({s, 0});
    std::vector<Box> unresolved;
    uint64_t visited = 0;
    int max_depth = 0;
    auto unresolved_diag = [&](const char* what) {
        Box all = unresolved[0];
        for (const Box& u : unresolved)
            for (int i = 0; i < 4; ++i) all[i] = hull(all[i], u[i]);
        diagnose_unresolved(all, unresolved, what);
    };
    std::vector<AcceptedBox>& boxes = work.boxes;
    bool ok = subdivide(std::move(stack), boxes, unresolved, visited, max_depth);
    st_.boxes_visited += visited;
    st_.max_depth_reached = std::max(st_.max_depth_reached, max_depth);
    if (!ok) {
        unresolved_diag(visited > o_.max_boxes ? "box budget exhausted"
                        : timed_out()          ? "time limit"
                                               : "depth limit");
        return false;
    }
    // Stage 3: crossings of every face; failed boxes are split and retried.
    RoundingGuard rounding;
    std::vector<AcceptedBox> done;
    for (int round = 0; !boxes.empty(); ++round) {
        std::vector<std::pair<Box, int>> retry;
        for (AcceptedBox& a : boxes) {
            // The faces the curve can cross at all. Krawczyk's operator over
            // the box for a regular u_p keeps every curve point of the box
            // in b[p] x X; when X lies strictly inside the box's other sides,
            // only the two u_p faces can hold crossings, and the six others
            // are not searched. Those are where searches are slow or fail:
            // faces nearly parallel to the curve (a variable the curve
            // hardly moves in, such as the profile parameter along an arc of
            // constant radius), which the curve need not cross at all.
            //
            // The same X bounds every curve point of the box, so the faces
            // searched are searched only over X (region), and a face of a
            // variable j != p whose value lies outside X_j holds none. Face
            // searches over the whole face spend most of their boxes far
            // from the curve, where the natural enclosure of F is loose.
            uint8_t search = 0xff; // bit 2 j + side
            Box region = a.box;
            for (int p = 0; p < 4; ++p) {
                if (!((a.mask >> p) & 1)) continue;
                const Contracted X = contract(p, a.box[p], a.box);
                if (X.empty) {
                    search = 0;
                    break;
                }
                for (int j = 0, n = 0; j < 4; ++j)
                    if (j != p) {
                        const Interval x = intersect(X.X[n++], region[j]);
                        if (is_nan(x)) {
                            search = 0;
                            break;
                        }
                        region[j] = x;
                    }
                if (!search) break;
                for (int j = 0; j < 4; ++j) {
                    if (!(region[j].lo > a.box[j].lo)) continue;
                    search &= uint8_t(~(1u << (2 * j)));
                }
                for (int j = 0; j < 4; ++j) {
                    if (!(region[j].hi < a.box[j].hi)) continue;
                    search &= uint8_t(~(1u << (2 * j + 1)));
                }
            }
            bool good = true;
            for (int j = 0; j < 4 && good; ++j)
                for (int side = 0; side < 2 && good; ++side) {
                    if (!((search >> (2 * j + side)) & 1)) continue;
                    good = face_search(a.box, region, j, side, a.crossings);
                    if (!good) {
                        const double c = side ? a.box[j].hi : a.box[j].lo;
                        // A narrow band: the plane moves off the value it
                        // had, not out of the whole region.
                        const double w = std::clamp(width(a.box[j]), 1e-9 * width(domain_[j]),
                                                    2e-3 * width(domain_[j]));
                        forbid(j, c - 2 * w, c + 2 * w);
                    }
                }
            const bool faces_ok = good;
            // A crossing on an edge is found on each face of it: merge them,
            // then keep edge and corner crossings only where the curve enters.
            if (good) {
                std::vector<Crossing> merged;
                for (const Crossing& c : a.crossings) {
                    bool dup = false;
                    for (Crossing& m : merged) {
                        bool overlap = true;
                        for (int i = 0; i < 4; ++i)
                            overlap &= !(c.box[i].hi < m.box[i].lo || c.box[i].lo > m.box[i].hi);
                        if (overlap) {
                            m.faces |= c.faces;
                            dup = true;
                            break;
                        }
                    }
                    if (!dup) merged.push_back(c);
                }
                a.crossings.clear();
                for (const Crossing& c : merged) {
                    if (std::popcount(unsigned(c.faces)) == 1) {
                        a.crossings.push_back(c);
                        continue;
                    }
                    const int e = enters(c);
                    if (e < 0) good = false;
                    if (e == 1) a.crossings.push_back(c);
                }
                good = good && a.crossings.size() % 2 == 0;
            }
            if (good) {
                if (a.crossings.empty())
                    ++st_.false_boxes;
                else
                    done.push_back(std::move(a));
                continue;
            }
            if (debugging()) {
                char extra[128];
                std::snprintf(extra, sizeof extra, "faces_ok=%d crossings=%zu round=%d",
                              int(faces_ok), a.crossings.size(), round);
                trace_box("box retry", k_, a.box, extra);
            }
            if (round >= 6 || timed_out()) {
                unresolved.push_back(a.box);
                continue;
            }
            // Split across the box's widest scaled side, off-centre.
            Interval Fv[3], J[3][4];
            FJ(a.box, Fv, J);
            const Probe pr = probe(a.box);
            const int d = split_dim(a.box, J, &pr);
            const double s = split_away(a.box, d, salt_ * 7919 + 1000 + uint64_t(round), pr);
            Box lo = a.box, hi = a.box;
            lo[d].hi = s;
            hi[d].lo = s;
            retry.push_back({lo, a.depth + 1});
            retry.push_back({hi, a.depth + 1});
        }
        boxes.clear();
        if (!unresolved.empty()) {
            unresolved_diag("face crossings unresolved");
            mark_retryable();
            return false;
        }
        if (retry.empty()) break;
        uint64_t v2 = 0;
        int d2 = 0;
        if (!subdivide(std::move(retry), boxes, unresolved, v2, d2)) {
            st_.boxes_visited += v2;
            unresolved_diag("face crossings unresolved");
            mark_retryable();
            return false;
        }
        st_.boxes_visited += v2;
    }
    boxes = std::move(done);
    st_.boxes_accepted += boxes.size();
    return true;
}

// ---------------------------------------------------------------- linking

struct UnionFind {
    std::vector<int> p;
    explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
    int find(int x) {
        while (p[x] != x) x = p[x] = p[p[x]];
        return x;
    }
    void unite(int a, int b) { p[find(a)] = find(b); }
};

// The patch edges (non-periodic domain bounds) the crossing lies on, as
// faces of its box: bit 0 an edge of patch a (u0 or u1), bit 1 one of patch
// b (u2 or u3); both at a corner of the pair's domain.
int edge_mask(const PairBaker& pb, const Box& bx, const Crossing& c) {
    const Box& dom = pb.domain();
    int m = 0;
    for (int v = 0; v < 4; ++v) {
        if (pb.periodic(v)) continue;
        const bool lo = ((c.faces >> (2 * v)) & 1) && bx[v].lo == dom[v].lo;
        const bool hi = ((c.faces >> (2 * v + 1)) & 1) && bx[v].hi == dom[v].hi;
        if (lo || hi) m |= v < 2 ? 1 : 2;
    }
    return m;
}

// Merges crossings shared by neighbouring boxes (and across periodic seams)
// into nodes, builds the arcs of each box and chains them into pieces.
bool link_pair(PairBaker& pb, PairWork& w) {
    RoundingGuard rounding; // width() and mid() below expect FE_UPWARD
    struct Ref {
        int box, idx;
    };
    std::vector<Ref> refs;
    for (int b = 0; b < int(w.boxes.size()); ++b)
        for (int i = 0; i < int(w.boxes[b].crossings.size()); ++i) refs.push_back({b, i});
    auto cr = [&](const Ref& r) -> Crossing& { return w.boxes[r.box].crossings[r.idx]; };
    const Box& dom = pb.domain();
    // Crossings found from two sides of a face (or across a periodic seam,
    // where the hi plane is the lo plane) are one node: their certified boxes
    // overlap. Sorted by u0 and swept, so only near ones are compared.
    auto image = [&](const Crossing& c, int v) {
        // The crossing's box moved by one period in v, towards the domain.
        Box b = c.box;
        const double period = dom[v].hi - dom[v].lo;
        if (c.box[v].lo <= dom[v].lo)
            b[v] = Interval(b[v].lo + period, b[v].hi + period);
        else if (c.box[v].hi >= dom[v].hi)
            b[v] = Interval(b[v].lo - period, b[v].hi - period);
        return b;
    };
    // Boxes are compared with a hair of slack: the generated code evaluates
    // a seam at lo and at hi with different rounding (sin(2 pi) is not 0),
    // so the two certified roots of one crossing differ by a few ulps.
    std::array<double, 4> slack;
    for (int i = 0; i < 4; ++i) slack[i] = 1e-11 * std::fmax(1.0, width(dom[i]));
    auto overlap4 = [&](const Box& x, const Box& y) {
        for (int i = 0; i < 4; ++i)
            if (x[i].hi + slack[i] < y[i].lo || x[i].lo > y[i].hi + slack[i]) return false;
        return true;
    };
    UnionFind uf(refs.size());
    std::vector<std::pair<Box, int>> keyed; // each crossing and its periodic images
    for (int r = 0; r < int(refs.size()); ++r) {
        const Crossing& c = cr(refs[r]);
        keyed.push_back({c.box, r});
        for (int v = 0; v < 4; ++v)
            if (pb.periodic(v) && (c.box[v].lo <= dom[v].lo || c.box[v].hi >= dom[v].hi))
                keyed.push_back({image(c, v), r});
    }
    std::sort(keyed.begin(), keyed.end(),
              [](const auto& x, const auto& y) { return x.first[0].lo < y.first[0].lo; });
    for (size_t i = 0; i < keyed.size(); ++i)
        for (size_t j = i + 1;
             j < keyed.size() && keyed[j].first[0].lo <= keyed[i].first[0].hi + slack[0]; ++j)
            if (refs[keyed[i].second].box != refs[keyed[j].second].box &&
                overlap4(keyed[i].first, keyed[j].first))
                uf.unite(keyed[i].second, keyed[j].second);
    std::map<int, int> node_of_root;
    std::vector<int> node_size;
    std::vector<bool> node_boundary;
    for (int r = 0; r < int(refs.size()); ++r) {
        const int root = uf.find(r);
        auto [it, fresh] = node_of_root.try_emplace(root, int(node_size.size()));
        if (fresh) {
            node_size.push_back(0);
            node_boundary.push_back(false);
        }
        Crossing& c = cr(refs[r]);
        c.node = it->second;
        ++node_size[c.node];
        // On a patch edge: a face of the box that is a non-periodic domain bound.
        const Box& bx = w.boxes[refs[r].box].box;
        for (int v = 0; v < 4; ++v) {
            if (pb.periodic(v)) continue;
            if (((c.faces >> (2 * v)) & 1) && bx[v].lo == dom[v].lo) node_boundary[c.node] = true;
            if (((c.faces >> (2 * v + 1)) & 1) && bx[v].hi == dom[v].hi)
                node_boundary[c.node] = true;
        }
    }
    // Arcs: in a box the curve is a graph over any regular variable p, so its
    // crossings sorted by u_p pair up consecutively into arcs.
    std::vector<Arc> arcs;
    for (int b = 0; b < int(w.boxes.size()); ++b) {
        AcceptedBox& a = w.boxes[b];
        const int p = std::countr_zero(unsigned(a.mask));
        std::vector<int> order(a.crossings.size());
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(),
                  [&](int x, int y) { return a.crossings[x].point[p] < a.crossings[y].point[p]; });
        for (size_t i = 0; i + 1 < order.size(); i += 2)
            arcs.push_back({b, order[i], order[i + 1]});
    }
    const int nodes = int(node_size.size());
    std::vector<std::vector<std::pair<int, int>>> inc(nodes); // (arc, end)
    for (int i = 0; i < int(arcs.size()); ++i) {
        inc[w.boxes[arcs[i].box].crossings[arcs[i].c0].node].push_back({i, 0});
        inc[w.boxes[arcs[i].box].crossings[arcs[i].c1].node].push_back({i, 1});
    }
    for (int n = 0; n < nodes; ++n) {
        const size_t want = node_boundary[n] ? 1 : 2;
        if (inc[n].size() != want) {
            const Crossing* c = nullptr;
            for (auto& a : w.boxes)
                for (auto& x : a.crossings)
                    if (x.node == n) c = &x;
            pb.diagnose(c->box, "inconsistent crossings",
                        "a curve crossing was found by " + std::to_string(inc[n].size()) +
                            " arc(s) instead of " + std::to_string(want) +
                            "; this points at a near-tangency or a bake defect: separate the "
                            "surfaces or raise shapesc bake --max-depth");
            pb.mark_retryable();
            return false;
        }
    }
    // Chain arcs into pieces: open ones from boundary nodes first, then cycles.
    std::vector<bool> used(arcs.size(), false);
    auto walk = [&](int arc, int from_end, Piece& piece) {
        int a = arc, e = from_end;
        while (true) {
            used[a] = true;
            Arc x = arcs[a];
            if (e == 1) std::swap(x.c0, x.c1);
            piece.arcs.push_back(x);
            const int node = w.boxes[x.box].crossings[x.c1].node;
            int next = -1, next_end = 0;
            for (auto [na, ne] : inc[node])
                if (na != a) next = na, next_end = ne;
            if (next < 0 || used[next]) {
                piece.closed = next >= 0;
                return;
            }
            a = next;
            e = next_end;
        }
    };
    for (int n = 0; n < nodes; ++n)
        if (node_boundary[n] && !used[inc[n][0].first]) {
            Piece p;
            p.pair = w.k;
            walk(inc[n][0].first, inc[n][0].second, p);
            w.pieces.push_back(std::move(p));
        }
    for (int i = 0; i < int(arcs.size()); ++i)
        if (!used[i]) {
            Piece p;
            p.pair = w.k;
            walk(i, 0, p);
            w.pieces.push_back(std::move(p));
        }
    return true;
}

// ---------------------------------------------------------------- stage 4-5

} // namespace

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
    auto scaled = [&](Interval x) { return Interval(-((-x.lo) * fscale), x.hi * fscale); };
    Interval Fv[3], J[3][4], Fu[3];
    kernels.pair_FJ_iv(pair, box(D).data(), Fv, J);
    for (int i = 0; i < 3; ++i) {
        Fv[i] = Fu[i] = scaled(Fv[i]);
        if (F_bound && !is_nan(Fv[i])) {
            const Interval cut = intersect(Fv[i], Interval(-(*F_bound)[i], (*F_bound)[i]));
            if (!is_nan(cut)) Fv[i] = cut;
        }
        for (int j = 0; j < 4; ++j) J[i][j] = scaled(J[i][j]);
    }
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
    for (const Interval& d : D) dmag = std::fmax(dmag, mag(d));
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
        out.image[j] = D[j] - (Gv[j] + eps + Er[j] + slack) + t;
        out.P0[j] = out.image[j] + r;
    }
    if (!finite(out.P0[0]) || !finite(out.P0[1]) || !finite(out.P0[2])) return unbounded();
    Interval H[3][4][4];
    kernels.pair_D2_iv(pair, box(out.P0).data(), H);
    double M = 0;
    std::array<double, 3> MF{};
    for (int i = 0; i < 3; ++i) {
        double row = 0;
        for (int j = 0; j < 4; ++j)
            for (int l = 0; l < 4; ++l) {
                if (j == var || l == var) continue;
                const Interval CH = pmul(R.C[i][0], scaled(H[0][j][l])) +
                                    pmul(R.C[i][1], scaled(H[1][j][l])) +
                                    pmul(R.C[i][2], scaled(H[2][j][l]));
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
    for (const Interval& d : D) thick |= d.lo < d.hi;
    if (thick && std::isfinite(M)) {
        Vec3 m;
        double rad = 0;
        for (int j = 0; j < 3; ++j) {
            m[j] = Interval(mid(D[j]));
            rad = std::fmax(rad, mag(D[j] - m[j]));
        }
        Interval Fm[3], Jm[3][4];
        kernels.pair_FJ_iv(pair, box(m).data(), Fm, Jm);
        for (int i = 0; i < 3; ++i) {
            Fm[i] = scaled(Fm[i]);
            for (int j = 0; j < 4; ++j) Jm[i][j] = scaled(Jm[i][j]);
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
    return out;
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

namespace {

struct Run {
    int var = 0;
    double lo = 0, hi = 0;
    std::vector<int> boxes;                       // boxes of the run's arcs
    std::vector<std::pair<double, double>> range; // each arc's u_p range (hull of its crossings)
};

class RegionBaker {
  public:
    RegionBaker(PairBaker& pb, const Options& o, const std::vector<AcceptedBox>& boxes)
        : pb_(pb), o_(o), boxes_(boxes), contracted_(boxes.size()) {}

    // Convergence regions for one run, appended to out; false on failure.
    bool convergence_regions(const Run& run, std::vector<curve::ConvergenceRegion>& out);

  private:
    bool convergence(const Run& run, double lo, double hi, const std::array<double, 3>& s,
                     int depth);
    bool prove(const Run& run, double lo, double hi, const std::array<double, 3>& s);
    bool enclose_curve(const Run& run, Interval I, Vec3& G, int max_steps);
    using Contracted = PairBaker::Contracted;
    Contracted contract(int p, Interval Ib, const Box& bx, int max_steps = 40) {
        return pb_.contract(p, Ib, bx, max_steps);
    }
    [[gnu::noinline]] std::array<double, 3> start_point(const Run& run, double c);
    Box box_of(int var, Interval I, const Vec3& dep) const {
        Box b;
        b[var] = I;
        for (int i = 0, n = 0; i < 4; ++i)
            if (i != var) b[i] = dep[n++];
        return b;
    }

    PairBaker& pb_;
    const Options& o_;
    const std::vector<AcceptedBox>& boxes_;
    std::vector<Contracted> contracted_; // per box, over its whole u_p range
    uint64_t regions_ = 0;
};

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
        const Contracted X = contract(p, Interval(c), bx);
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
bool RegionBaker::prove(const Run& run, double lo, double hi, const std::array<double, 3>& s) {
    const int p = run.var;
    const Interval I(lo, hi);
    const Vec3 D0{Interval(s[0]), Interval(s[1]), Interval(s[2])};
    double K_prev = INFINITY;
    std::optional<Vec3> G;
    int G_steps = 0;
    KantorovichStep step;
    // The limit is the curve point: see below.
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
                R0 = std::fmax(R0, far);
            }
            if (inside && beta * M * R0 < 1.0) return true; // rounded up (FE_UPWARD)
        }
        Vec3 S;
        for (int j = 0; j < 3; ++j) S[j] = hull(P0[j], G[j]);
        Interval Fs[3], Js[3][4];
        pb_.FJ(box_of(p, I, S), Fs, Js);
        if (regularity(drop_column(Js, p)).regular) return true;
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
        if (regularity(drop_column(Js, p)).regular) return true;
        return false;
    };
    for (int k = 0; k <= o_.max_images; ++k) {
        const Vec3 D_prev = k == 0 ? D0 : step.image; // the iterates x_k(c)
        step = k == 0 ? pb_.kantorovich(p, I, D0) : pb_.kantorovich(p, I, step);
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

// The paper's convergence(): the same start point, the parameter interval
// halved for the proof only, both halves proven.
bool RegionBaker::convergence(const Run& run, double lo, double hi, const std::array<double, 3>& s,
                              int depth) {
    if (pb_.timed_out()) return false;
    if (prove(run, lo, hi, s)) return true;
    if (depth >= o_.max_proof_depth) return false;
    const double m = 0.5 * lo + 0.5 * hi;
    if (!(m > lo && m < hi)) return false;
    return convergence(run, lo, m, s, depth + 1) && convergence(run, m, hi, s, depth + 1);
}

// Covering the run greedily from its low end: each region is the longest
// provable one found by bisecting its length (the paper halves a failed
// interval instead, which stores up to twice as many regions when the
// provable length is just under a power-of-two fraction of the run).
bool RegionBaker::convergence_regions(const Run& run, std::vector<curve::ConvergenceRegion>& out) {
    RoundingGuard rounding;
    double a = run.lo;
    const double total = run.hi - run.lo;
    while (a < run.hi) {
        if (pb_.timed_out() || ++regions_ > o_.max_conv_regions) return false;
        auto attempt = [&](double b, std::array<double, 3>& s) {
            s = start_point(run, 0.5 * a + 0.5 * b);
            // The pieces at both ends, at the finest split, first: they lie
            // farthest from the start point and fail first when [a, b] is
            // too long, and convergence() would otherwise prove all of one
            // half before it reached the failing end of the other.
            const double leaf = std::ldexp(b - a, -o_.max_proof_depth);
            if (leaf > 0 && a + leaf < b &&
                (!prove(run, a, a + leaf, s) || !prove(run, b - leaf, b, s)))
                return false;
            return convergence(run, a, b, s, 0);
        };
        std::array<double, 3> s;
        if (attempt(run.hi, s)) {
            out.push_back({a, run.hi, s});
            break;
        }
        double good = 0, bad = run.hi - a;
        std::array<double, 3> good_s{};
        // Halve until something is proven, then bisect between the two.
        for (int depth = 0; good == 0 && depth < o_.max_conv_depth; ++depth) {
            const double len = 0.5 * bad;
            if (!(a + len > a)) break;
            if (attempt(a + len, s))
                good = len, good_s = s;
            else
                bad = len;
        }
        if (good == 0) {
            if (debugging())
                std::fprintf(stderr, "bake: no convergence region for var %d from %.17g\n", run.var,
                             a);
            return false;
        }
        for (int it = 0; it < 4 && bad - good > 0.02 * total; ++it) {
            const double len = 0.5 * good + 0.5 * bad;
            if (attempt(a + len, s))
                good = len, good_s = s;
            else
                bad = len;
        }
        const double b = a + good;
        out.push_back({a, b, good_s});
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

// ---------------------------------------------------------------- object

struct Cell {
    Interval u, v;
    std::array<Interval, 3> p;
};

// Interval bounds of a patch on a grid of cells whose lines are jittered off
// the symmetric values.
std::vector<Cell> patch_cells(const Module& m, int patch, int n) {
    RoundingGuard rounding;
    const PatchDesc& d = m.patches[patch];
    std::vector<double> us(n + 1), vs(n + 1);
    for (int i = 0; i <= n; ++i) {
        const double t = (i == 0 || i == n)
                             ? double(i) / n
                             : (i + 0.2 * jitter(Box{Interval(i), Interval(patch)}, 5)) / n;
        us[i] = i == n ? d.hi[0] : d.lo[0] + (d.hi[0] - d.lo[0]) * t;
        vs[i] = i == n ? d.hi[1] : d.lo[1] + (d.hi[1] - d.lo[1]) * t;
    }
    std::vector<Cell> cells;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            Cell c;
            c.u = Interval(us[i], us[i + 1]);
            c.v = Interval(vs[j], vs[j + 1]);
            Interval P[3];
            m.kernels.patch_eval_iv(patch, c.u, c.v, P);
            for (int k = 0; k < 3; ++k) c.p[k] = P[k];
            cells.push_back(c);
        }
    return cells;
}

bool overlap(const std::array<Interval, 3>& a, const std::array<Interval, 3>& b) {
    for (int i = 0; i < 3; ++i)
        if (!(a[i].hi >= b[i].lo && a[i].lo <= b[i].hi)) {
            if (!is_nan(a[i]) && !is_nan(b[i])) return false;
        }
    return true;
}

// An adapter for curve_eval over the module's point kernels.
struct ModuleKernel {
    const Module* m;
    void fj(uint32_t pair, const double* u, double* F, double (*J)[4]) const {
        m->kernels.pair_FJ(int(pair), u, F, J);
    }
    void point(uint32_t pair, const double* u, double* P) const {
        m->kernels.patch_eval(m->pairs[pair].a, u[0], u[1], P);
    }
};

// Cross-pair linking: an open end of a piece on an edge of patch a (or b)
// continues in a piece of the pair with the neighbouring patch of the same
// solid, at the same 3D point.
void link_pieces(const Module& m, std::vector<PairWork>& works, double tol) {
    struct End {
        int work, piece, end;
    };
    std::vector<End> ends;
    for (int w = 0; w < int(works.size()); ++w)
        for (int p = 0; p < int(works[w].pieces.size()); ++p) {
            const Piece& pc = works[w].pieces[p];
            if (pc.closed) continue;
            for (int e = 0; e < 2; ++e)
                if (pc.end_edges[e] != 0) ends.push_back({w, p, e});
        }
    if (debugging())
        for (const End& e : ends) {
            const Piece& pc = works[e.work].pieces[e.piece];
            std::fprintf(stderr,
                         "bake: open end pair %d piece %d end %d var %d at (%.12g, %.12g, %.12g)\n",
                         works[e.work].k, e.piece, e.end, pc.end_edges[e.end],
                         pc.end_point[e.end][0], pc.end_point[e.end][1], pc.end_point[e.end][2]);
        }
    for (size_t i = 0; i < ends.size(); ++i) {
        Piece& A = works[ends[i].work].pieces[ends[i].piece];
        if (A.link[ends[i].end] >= 0) continue;
        const PairDesc& pa = m.pairs[works[ends[i].work].k];
        const int ma = A.end_edges[ends[i].end];
        int best = -1;
        double best_d = tol;
        for (size_t j = 0; j < ends.size(); ++j) {
            if (j == i) continue;
            Piece& B = works[ends[j].work].pieces[ends[j].piece];
            if (B.link[ends[j].end] >= 0) continue;
            const PairDesc& pb = m.pairs[works[ends[j].work].k];
            const int mb = B.end_edges[ends[j].end];
            if (pb.csg != pa.csg || (pb.a == pa.a && pb.b == pa.b)) continue;
            // Across an edge of a to the neighbouring patch of a's solid, of b
            // to b's, or both at a corner of the pair's domain.
            if (pb.a != pa.a &&
                (!(ma & 1) || !(mb & 1) || m.patches[pb.a].solid != m.patches[pa.a].solid))
                continue;
            if (pb.b != pa.b &&
                (!(ma & 2) || !(mb & 2) || m.patches[pb.b].solid != m.patches[pa.b].solid))
                continue;
            const auto& x = A.end_point[ends[i].end];
            const auto& y = B.end_point[ends[j].end];
            const double d = std::fmax(std::fmax(std::fabs(x[0] - y[0]), std::fabs(x[1] - y[1])),
                                       std::fabs(x[2] - y[2]));
            if (d < best_d) best_d = d, best = int(j);
        }
        if (best < 0) continue;
        Piece& B = works[ends[best].work].pieces[ends[best].piece];
        A.link[ends[i].end] = int(best);
        A.link_end[ends[i].end] = ends[best].end;
        B.link[ends[best].end] = int(i);
        B.link_end[ends[best].end] = ends[i].end;
    }
    // Links are stored as indices into `ends`; resolve them to (work, piece)
    // below via the same table.
    for (auto& w : works)
        for (auto& p : w.pieces)
            for (int e = 0; e < 2; ++e)
                if (p.link[e] >= 0) {
                    const End& o = ends[p.link[e]];
                    p.link[e] = o.work * 65536 + o.piece; // packed (work, piece)
                }
}

} // namespace

Result bake(const Module& module, const Options& options) {
    Result result;
    std::vector<int> objects;
    if (options.object >= 0)
        objects.push_back(options.object);
    else
        for (int o = 0; o < int(module.objects.size()); ++o) objects.push_back(o);
    const size_t total_pairs = module.pairs.size();
    size_t pairs_done = 0;
    for (int obj : objects) {
        std::vector<int> pairs;
        for (int k = 0; k < int(module.pairs.size()); ++k)
            if (module.pairs[k].object == obj && (options.pair < 0 || options.pair == k))
                pairs.push_back(k);
        if (pairs.empty()) continue;
        ObjectResult out;
        out.object = obj;
        out.name = obj < int(module.objects.size()) ? module.objects[obj] : std::to_string(obj);
        Stats& st = out.stats;
        st.pairs = pairs.size();
        // Stage 1: cell bounds of every patch in a pair, the object's frame.
        const auto t0 = Clock::now();
        constexpr int grid = 8;
        std::map<int, std::vector<Cell>> cells;
        for (int k : pairs)
            for (int p : {module.pairs[k].a, module.pairs[k].b})
                if (!cells.count(p)) cells[p] = patch_cells(module, p, grid);
        std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
        for (auto& [p, cs] : cells)
            for (const Cell& c : cs)
                for (int i = 0; i < 3; ++i)
                    if (finite(c.p[i])) {
                        lo[i] = std::fmin(lo[i], c.p[i].lo);
                        hi[i] = std::fmax(hi[i], c.p[i].hi);
                    }
        double size = 0;
        for (int i = 0; i < 3; ++i) size = std::fmax(size, hi[i] - lo[i]);
        if (!(size > 0) || !std::isfinite(size)) size = 1.0;
        out.curves.scale = size;
        for (int i = 0; i < 3; ++i)
            out.curves.origin[i] = std::isfinite(lo[i]) ? 0.5 * lo[i] + 0.5 * hi[i] : 0.0;
        const double fscale = std::ldexp(1.0, -std::ilogb(size));
        // Seeds: 4D cell pairs whose 3D bounds overlap.
        std::vector<std::pair<int, std::vector<Box>>> seeded;
        for (int k : pairs) {
            const auto& ca = cells[module.pairs[k].a];
            const auto& cb = cells[module.pairs[k].b];
            std::vector<Box> seeds;
            for (const Cell& x : ca)
                for (const Cell& y : cb)
                    if (overlap(x.p, y.p)) seeds.push_back({x.u, x.v, y.u, y.v});
            if (seeds.empty())
                ++st.pairs_culled;
            else
                seeded.push_back({k, std::move(seeds)});
        }
        st.t_cull_s = seconds_since(t0);
        // Stages 2-3 per pair.
        const auto t1 = Clock::now();
        std::vector<PairWork> works;
        std::vector<std::unique_ptr<PairBaker>> bakers;
        for (auto& [k, seeds] : seeded) {
            const auto t_pair = Clock::now();
            const uint64_t visited_before = st.boxes_visited;
            Box seed_hull = seeds[0];
            for (const Box& b : seeds)
                for (int i = 0; i < 4; ++i) seed_hull[i] = hull(seed_hull[i], b[i]);
            auto pb = std::make_unique<PairBaker>(module, options, k, fscale, st, out.unresolved);
            PairWork w;
            bool ok = false;
            for (int attempt = 0; attempt < 6; ++attempt) {
                // The hull and the cells both with salt 0: a pair that
                // bakes from the cells bakes as it did before the hull came.
                pb->start_attempt(uint64_t(attempt == 0 ? 0 : attempt - 1));
                w = PairWork{};
                w.k = k;
                // The first attempt starts from the hull of the pair's seed
                // cells: the cell grid's lines are fixed planes, and started
                // from the cells themselves a curve running along one of
                // them (a groove's edge along the tire) failed every face
                // search there. The hull also holds what lies between the
                // cells (the collapsed centre of a cap coplanar with another
                // one, whose cells do not overlap): whatever ends the first
                // attempt, the second starts from the cells; later ones from
                // the whole domain, with other split points.
                const std::vector<Box> whole{pb->domain()};
                const std::vector<Box> start = attempt == 0   ? std::vector<Box>{seed_hull}
                                               : attempt == 1 ? seeds
                                                              : whole;
                ok = pb->curves(start, w) && link_pair(*pb, w);
                if (ok || (attempt > 0 && !pb->retryable())) break;
            }
            if (!ok) pb->flush();
            const size_t pieces = ok ? w.pieces.size() : 0; // for the trace below
            if (ok && !w.pieces.empty()) {
                // End points of open pieces, for linking across patches.
                for (Piece& pc : w.pieces) {
                    if (pc.closed) continue;
                    for (int e = 0; e < 2; ++e) {
                        const Arc& arc = e == 0 ? pc.arcs.front() : pc.arcs.back();
                        const Crossing& c = w.boxes[arc.box].crossings[e == 0 ? arc.c0 : arc.c1];
                        const int em = edge_mask(*pb, w.boxes[arc.box].box, c);
                        if (em == 0) continue;
                        pc.end_edges[e] = em;
                        double P[3];
                        point_eval(module, module.pairs[k].a, c.point[0], c.point[1], P);
                        for (int i = 0; i < 3; ++i) pc.end_point[e][i] = P[i] * fscale;
                    }
                }
                works.push_back(std::move(w));
                bakers.push_back(std::move(pb));
            }
            if (debugging() &&
                (seconds_since(t_pair) > 0.2 || std::getenv("SHAPES_BAKE_DEBUG")[0] == '6'))
                std::fprintf(stderr, "bake: pair %d curves took %.3f s, %llu boxes, %zu pieces\n",
                             k, seconds_since(t_pair),
                             (unsigned long long)(st.boxes_visited - visited_before), pieces);
            ++pairs_done;
            if (options.progress) options.progress(pairs_done, total_pairs);
        }
        link_pieces(module, works, 1e-7);
        st.t_param_s = seconds_since(t1);
        // Orientation: walk each chain of linked pieces from its first piece
        // so that every link runs from a piece's end to the next one's start.
        const auto unpack = [&](int packed) -> Piece& {
            return works[packed / 65536].pieces[packed % 65536];
        };
        std::map<const Piece*, uint32_t> curve_index;
        std::vector<Piece*> order;
        {
            std::map<const Piece*, bool> seen;
            for (auto& w : works)
                for (auto& p : w.pieces) {
                    if (seen[&p]) continue;
                    // Backwards (out through end 0) to the chain's first piece;
                    // a cycle brings us back to p.
                    Piece* cur = &p;
                    int from = 0;
                    for (size_t steps = 0; cur->link[from] >= 0; ++steps) {
                        Piece& nx = unpack(cur->link[from]);
                        const int e = cur->link_end[from];
                        if (&nx == &p || steps > order.size() + 65536) {
                            cur = &p;
                            from = 0;
                            break;
                        }
                        cur = &nx;
                        from = 1 - e;
                    }
                    int first_end = from; // the start of the chain
                    while (cur && !seen[cur]) {
                        seen[cur] = true;
                        cur->reversed = first_end == 1;
                        order.push_back(cur);
                        const int out_end = 1 - first_end;
                        if (cur->link[out_end] < 0) break;
                        first_end = cur->link_end[out_end];
                        cur = &unpack(cur->link[out_end]);
                    }
                }
        }
        for (size_t i = 0; i < order.size(); ++i) curve_index[order[i]] = uint32_t(i);
        // Stages 4-5.
        const auto t2 = Clock::now();
        curve::CurveSet& cs = out.curves;
        std::map<int, size_t> work_of;
        for (size_t w = 0; w < works.size(); ++w) work_of[works[w].k] = w;
        std::vector<bool> pair_failed(module.pairs.size(), false);
        std::vector<bool> stage_started(module.pairs.size(), false);
        struct Built {
            std::vector<curve::ParamRegion> regions;
            std::vector<curve::ConvergenceRegion> conv;
        };
        std::vector<Built> built(order.size());
        for (size_t i = 0; i < order.size(); ++i) {
            Piece& pc = *order[i];
            PairWork& w = works[work_of[pc.pair]];
            if (pair_failed[pc.pair]) continue;
            if (pc.reversed) {
                std::reverse(pc.arcs.begin(), pc.arcs.end());
                for (Arc& a : pc.arcs) std::swap(a.c0, a.c1);
            }
            PairBaker& pb = *bakers[work_of[pc.pair]];
            if (!stage_started[pc.pair]) {
                pb.start_stage();
                stage_started[pc.pair] = true;
            }
            RegionBaker rb(pb, options, w.boxes);
            for (const Run& run : runs_of(pb, pc, w.boxes)) {
                const auto t_run = Clock::now();
                curve::ParamRegion pr;
                pr.var = uint8_t(run.var);
                pr.lo = run.lo;
                pr.hi = run.hi;
                std::vector<curve::ConvergenceRegion> conv;
                if (!rb.convergence_regions(run, conv)) {
                    Box b = w.boxes[run.boxes[0]].box;
                    b[run.var] = Interval(run.lo, run.hi);
                    pb.diagnose(b, pb.timed_out() ? "time limit" : "convergence not proven",
                                "Newton convergence could not be proven for this part of the "
                                "curve within the limits (shapesc bake --max-conv-depth, "
                                "--max-proof-depth, "
                                "--time-limit); the "
                                "surfaces are close to tangent or badly scaled here");
                    pair_failed[pc.pair] = true;
                    break;
                }
                if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '6')
                    std::fprintf(stderr,
                                 "bake: pair %d run u%d [%.6g, %.6g] (%zu boxes): %zu "
                                 "convergence regions in %.3f s\n",
                                 pc.pair, run.var, run.lo, run.hi, run.boxes.size(), conv.size(),
                                 seconds_since(t_run));
                std::sort(conv.begin(), conv.end(),
                          [](const auto& x, const auto& y) { return x.lo < y.lo; });
                pr.first_conv = uint32_t(built[i].conv.size());
                pr.conv_count = uint32_t(conv.size());
                built[i].regions.push_back(pr);
                built[i].conv.insert(built[i].conv.end(), conv.begin(), conv.end());
            }
        }
        // Assemble the CurveSet, leaving out failed pairs (and unlinking
        // their pieces).
        std::vector<uint32_t> final_index(order.size(), curve::no_curve);
        for (size_t i = 0; i < order.size(); ++i) {
            if (pair_failed[order[i]->pair] || built[i].regions.empty()) continue;
            final_index[i] = uint32_t(cs.curves.size());
            curve::Curve c;
            c.pair = uint32_t(order[i]->pair);
            c.closed = order[i]->closed;
            c.first_region = uint32_t(cs.regions.size());
            c.region_count = uint32_t(built[i].regions.size());
            const uint32_t base = uint32_t(cs.conv.size());
            for (curve::ParamRegion pr : built[i].regions) {
                pr.first_conv += base;
                cs.regions.push_back(pr);
            }
            cs.conv.insert(cs.conv.end(), built[i].conv.begin(), built[i].conv.end());
            cs.curves.push_back(c);
        }
        for (size_t i = 0; i < order.size(); ++i) {
            if (final_index[i] == curve::no_curve) continue;
            curve::Curve& c = cs.curves[final_index[i]];
            const Piece& pc = *order[i];
            const int out_end = pc.reversed ? 0 : 1;
            if (pc.link[out_end] >= 0) {
                const size_t j = curve_index[&unpack(pc.link[out_end])];
                if (final_index[j] != curve::no_curve) {
                    c.next = final_index[j];
                    cs.curves[final_index[j]].prev = final_index[i];
                }
            }
        }
        for (auto& pb : bakers) pb->flush();
        st.t_conv_s = seconds_since(t2);
        for (size_t k = 0; k < module.pairs.size(); ++k)
            if (module.pairs[k].object == obj && !pair_failed[k] && work_of.count(int(k)))
                ++st.pairs_with_curves;
        // Newton from the stored start points, as the run time does it.
        ModuleKernel kernel{&module};
        uint64_t iters = 0;
        for (uint32_t ci = 0; ci < cs.curves.size(); ++ci) {
            const curve::Curve& c = cs.curves[ci];
            for (uint32_t r = c.first_region; r < c.first_region + c.region_count; ++r) {
                const curve::ParamRegion& pr = cs.regions[r];
                for (uint32_t q = pr.first_conv; q < pr.first_conv + pr.conv_count; ++q) {
                    const auto& cr = cs.conv[q];
                    for (int t = 0; t <= 4; ++t) {
                        const double v =
                            t == 4 ? cr.hi : std::fmin(cr.lo + (cr.hi - cr.lo) * (t / 4.0), cr.hi);
                        const curve::CurvePoint p = curve::evaluate(cs, ci, r, v, kernel);
                        ++st.newton_samples;
                        if (p.status == curve::Status::Converged)
                            iters += p.iterations;
                        else
                            ++st.newton_failures; // OutOfRange cannot happen: v is in [lo, hi]
                    }
                }
            }
        }
        const uint64_t ok = st.newton_samples - st.newton_failures;
        st.newton_iterations_mean = ok ? double(iters) / double(ok) : 0.0;
        result.objects.push_back(std::move(out));
    }
    return result;
}

VerifyReport verify(const Module& module, const curve::CurveSet& cs, uint64_t samples,
                    uint64_t seed, double residual_tol, double agree_tol) {
    VerifyReport rep;
    if (cs.conv.empty() || samples == 0) return rep;
    // (curve, region, conv) of every convergence region.
    struct Where {
        uint32_t curve, region, conv;
    };
    std::vector<Where> all;
    for (uint32_t ci = 0; ci < cs.curves.size(); ++ci) {
        const curve::Curve& c = cs.curves[ci];
        for (uint32_t r = c.first_region; r < c.first_region + c.region_count; ++r)
            for (uint32_t q = cs.regions[r].first_conv;
                 q < cs.regions[r].first_conv + cs.regions[r].conv_count; ++q)
                all.push_back({ci, r, q});
    }
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<size_t> pick(0, all.size() - 1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    ModuleKernel kernel{&module};
    const double fscale = std::ldexp(1.0, -std::ilogb(cs.scale > 0 ? cs.scale : 1.0));
    uint64_t iters = 0;
    auto fail = [&](const std::string& why) {
        if (rep.failures.size() < 8) rep.failures.push_back(why);
    };
    for (uint64_t n = 0; n < samples; ++n) {
        const Where w = all[pick(rng)];
        const curve::ConvergenceRegion& cr = cs.conv[w.conv];
        const curve::ParamRegion& pr = cs.regions[w.region];
        const double t = unit(rng);
        const double c = n % 64 == 0 ? cr.lo : n % 64 == 1 ? cr.hi : cr.lo + (cr.hi - cr.lo) * t;
        const double cc = std::clamp(c, cr.lo, cr.hi);
        ++rep.samples;
        const curve::CurvePoint p = curve::evaluate(cs, w.curve, w.region, cc, kernel);
        char buf[256];
        if (p.status != curve::Status::Converged) {
            std::snprintf(buf, sizeof buf, "curve %u region %u: u%d = %.17g did not converge",
                          w.curve, w.region, int(pr.var), cc);
            fail(buf);
            continue;
        }
        ++rep.converged;
        iters += p.iterations;
        const double rel = p.residual / cs.scale;
        rep.max_residual = std::fmax(rep.max_residual, rel);
        if (!(rel <= residual_tol)) {
            std::snprintf(buf, sizeof buf,
                          "curve %u region %u: u%d = %.17g residual %.3g of the size", w.curve,
                          w.region, int(pr.var), cc, rel);
            fail(buf);
            continue;
        }
        // Krawczyk about the returned point, u_var fixed at c.
        const int var = pr.var;
        const int k = int(cs.curves[w.curve].pair);
        bool ok = false;
        {
            RoundingGuard rounding;
            Vec3 X, m, d;
            for (int i = 0, j = 0; i < 4; ++i)
                if (i != var) {
                    const double v = p.u[i];
                    const double e = agree_tol * std::fmax(1.0, std::fabs(v));
                    X[j] = Interval(-(e - v), v + e);
                    m[j] = Interval(v);
                    d[j] = X[j] - m[j];
                    ++j;
                }
            auto box = [&](const Vec3& dep) {
                std::array<Interval, 4> b;
                b[var] = Interval(cc);
                for (int i = 0, j = 0; i < 4; ++i)
                    if (i != var) b[i] = dep[j++];
                return b;
            };
            Interval Fv[3], J[3][4], Fm[3];
            module.kernels.pair_FJ_iv(k, box(X).data(), Fv, J);
            module.kernels.pair_F_iv(k, box(m).data(), Fm);
            for (int i = 0; i < 3; ++i) {
                Fm[i] = Interval(-((-Fm[i].lo) * fscale), Fm[i].hi * fscale);
                for (int j = 0; j < 4; ++j)
                    J[i][j] = Interval(-((-J[i][j].lo) * fscale), J[i][j].hi * fscale);
            }
            const Regularity R = regularity(drop_column(J, var));
            if (R.regular) {
                const Vec3 CF = mul(R.C, Vec3{Fm[0], Fm[1], Fm[2]});
                const Vec3 Ed = mul(R.E, d);
                ok = true;
                for (int j = 0; j < 3; ++j) {
                    const Interval K = m[j] - CF[j] + Ed[j];
                    ok = ok && K.lo > X[j].lo && K.hi < X[j].hi;
                }
            }
        }
        if (!ok) {
            std::snprintf(buf, sizeof buf,
                          "curve %u region %u: u%d = %.17g: no root certified within %.0e of the "
                          "Newton result",
                          w.curve, w.region, var, cc, agree_tol);
            fail(buf);
            continue;
        }
        ++rep.certified;
    }
    rep.mean_iterations = rep.converged ? double(iters) / double(rep.converged) : 0.0;
    return rep;
}

} // namespace shapes::bake
