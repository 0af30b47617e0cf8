// What the bake's translation units share (the bake itself is described in
// bake.cpp): the pair's working types and PairBaker (stages 2-3, pair.cpp),
// the linking of a pair's boxes into pieces (link.cpp), the runs and
// RegionBaker (stages 4-5, regions.cpp, with the Kantorovich step), and the
// small helpers they all use. Internal to runtime/bake: nothing here is
// installed or part of shapes/bake.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cfenv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ivla.hpp"
#include "shapes/bake.hpp"
#include "shapes/curve_eval.hpp"

namespace shapes::bake {

// A step of the convergence proof (regions.cpp, beside kantorovich_step),
// without a RoundingGuard of its own: callers hold one.
KantorovichStep step_impl(const Kernels& kernels, int pair, int var, Interval I,
                          const std::array<Interval, 3>& D, double fscale,
                          const std::array<double, 3>* F_bound);
// sloped_start without a RoundingGuard of its own: callers hold one.
SlopedStart sloped_start_impl(const Kernels& kernels, int pair, int var, Interval I, double m_lo,
                              double m_hi, const std::array<double, 3>& s,
                              const std::array<double, 3>& g, double fscale);

namespace detail {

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
[[gnu::noinline]] inline void point_eval(const Module& m, int patch, double u, double v,
                                         double P[3]) {
    NearestScope nearest;
    m.kernels.patch_eval(patch, u, v, P);
}

// SHAPES_BAKE_DEBUG=1 in the environment traces failures on stderr; 2 adds
// every proof step, 3 crossing refinement, 4 deep splits, 5 every 5000th
// box, 6 every pair's time and box count and every run's proof time, 7 every
// accepted box, 8 the split planes kept off the curve (split_away).
inline bool debugging() {
    static const bool on = std::getenv("SHAPES_BAKE_DEBUG") != nullptr;
    return on;
}
inline void trace_box(const char* what, int pair, const std::array<Interval, 4>& b,
                      const char* extra = "") {
    if (!debugging()) return;
    std::fprintf(
        stderr,
        "bake: pair %d %s u0=[%.17g,%.17g] u1=[%.17g,%.17g] u2=[%.17g,%.17g] u3=[%.17g,%.17g] %s\n",
        pair, what, b[0].lo, b[0].hi, b[1].lo, b[1].hi, b[2].lo, b[2].hi, b[3].lo, b[3].hi, extra);
}

inline double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A deterministic jitter in [-1, 1] from a box's bits: split points move off
// symmetric values without making the bake irreproducible.
inline double jitter(const Box& b, uint64_t salt) {
    uint64_t h = 0x9e3779b97f4a7c15ull ^ salt;
    for (const Interval& x : b) {
        uint64_t v;
        std::memcpy(&v, &x.lo, 8);
        h = (h ^ v) * 0xff51afd7ed558ccdull;
        h ^= h >> 33;
    }
    return double(h >> 11) * 0x1p-53 * 2.0 - 1.0;
}

inline double split_point(Interval x, double j) {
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

// F = f_a - f_b and its Jacobian [da/du0 da/du1 -db/du2 -db/du3] from the
// two sides' positions and first derivatives: double in round-to-nearest,
// Interval under a RoundingGuard (the generated pair_FJ's operations).
template <class T>
void compose_FJ(const T A[3], const T Au[3], const T Av[3], const T B[3], const T Bu[3],
                const T Bv[3], T F[3], T J[3][4]) {
    for (int i = 0; i < 3; ++i) {
        F[i] = A[i] - B[i];
        J[i][0] = Au[i];
        J[i][1] = Av[i];
        J[i][2] = -Bu[i];
        J[i][3] = -Bv[i];
    }
}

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
    const Kernels& kernels() const { return m_.kernels; }
    int pair() const { return k_; }
    double fscale() const { return fscale_; }
    bool periodic(int j) const { return periodic_[j]; }

    // F and J over b, as Kernels::pair_FJ_iv computes them (the same
    // operations, so the same bits), each side's kernel skipped when its
    // two intervals are those of the previous call: a box split along one
    // side's variable is followed, depth first, by its child, whose other
    // side is the same.
    void FJ(const Box& b, Interval F[3], Interval J[3][4]) const {
        RoundingGuard rounding;
        const Side& A = side(0, b[0], b[1]);
        const Side& B = side(1, b[2], b[3]);
        compose_FJ(A.P, A.Pu, A.Pv, B.P, B.Pu, B.Pv, F, J);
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
    // H, if given, receives the second derivatives over b.
    bool tighten_J(const Box& b, Interval J[3][4], Interval (*H_out)[4][4] = nullptr) const {
        Box m = b;
        for (int j = 0; j < 4; ++j) m[j] = Interval(mid(b[j]));
        Interval Fm[3], Jm[3][4], H_own[3][4][4];
        Interval(*H)[4][4] = H_out ? H_out : H_own;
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
    // The first step from a start that moves with c (a sloped start): every
    // start x0(c) in D, |F_i(c, x0(c))| <= F_bound[i].
    KantorovichStep kantorovich(int var, Interval I, const std::array<Interval, 3>& D,
                                const std::array<double, 3>& F_bound) const {
        return step_impl(m_.kernels, k_, var, I, D, fscale_, &F_bound);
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
    // The same, with this condition and advice where the geometry shows no
    // singular point and no tangency (a convergence proof that failed), and
    // where near_singular > 0, a curve passing near a singular point (|f_u x
    // f_v| / |f|^2 below it) named as the cause.
    void diagnose_unresolved(const Box& hull, const std::vector<Box>& boxes,
                             const std::string& condition, const std::string& advice,
                             double near_singular);

  private:
    // The last position and first derivatives of each side's patch, by
    // the bits of its two intervals.
    struct Side {
        bool valid = false;
        std::array<uint64_t, 4> key{};
        Interval P[3], Pu[3], Pv[3];
    };
    mutable Side sides_[2];
    const Side& side(int s, const Interval& u, const Interval& v) const {
        Side& c = sides_[s];
        const std::array<uint64_t, 4> key = {
            std::bit_cast<uint64_t>(u.lo), std::bit_cast<uint64_t>(u.hi),
            std::bit_cast<uint64_t>(v.lo), std::bit_cast<uint64_t>(v.hi)};
        if (!c.valid || c.key[0] != key[0] || c.key[1] != key[1] || c.key[2] != key[2] ||
            c.key[3] != key[3]) {
            const PairDesc& p = m_.pairs[size_t(k_)];
            m_.kernels.patch_ed1_iv(s == 0 ? p.a : p.b, u, v, c.P, c.Pu, c.Pv);
            c.key = key;
            c.valid = true;
        }
        return c;
    }

    // Exact for a power of two unless the product is subnormal; the lower
    // bound is then rounded down (FE_UPWARD is in force).
    Interval scaled(Interval x) const { return {-((-x.lo) * fscale_), x.hi * fscale_}; }
    uint8_t regular_mask(const Interval J[3][4]) const;
    // Condition 5 on a . F for the directions a orthogonal to two of the
    // midpoint Jacobian's columns (mean value form about m).
    bool excludes_rotated(const Box& b, const Box& m, const Interval Fm[3],
                          const Interval J[3][4]) const;
    // Point F and J at a box's centre, or on the curve where least-norm
    // Newton from the centre converges, and the curve's tangent there,
    // taken once per box for the split heuristics.
    struct Probe {
        double u[4], F[3], J[3][4];
        std::array<double, 4> t;
        // The least-norm Newton step from the centre, -J^T (J J^T)^-1 F,
        // stays inside the box: the curve is likely near or in it.
        bool near = false;
    };
    [[gnu::noinline]] Probe probe(const Box& b) const;
    bool onto_curve(const Box& x, double* v, double* F, double (&J)[3][4]) const;
    int split_dim(const Box& b, const Interval J[3][4], const Probe* along_curve) const;
    // The side whose halving cuts ||E|| of condition 6 most, from the second
    // derivatives over b; -1 when that cannot be told.
    int split_for_regularity(const Box& b, const Interval J[3][4], const Interval H[3][4][4],
                             uint8_t mask) const;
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
    // Jx, when given, receives F's Jacobian over x (after tighten_J where
    // that was tried).
    bool krawczyk_face(const Box& x, int j, Vec3& K, bool& inside, bool& empty,
                       Interval (*Jx)[4] = nullptr) const;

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
    double split_plane(const Box& b, int d, uint64_t salt, const Probe& pr) const;
    double off_curve(const Box& b, int d, double s, const Probe& pr) const;
    std::vector<Diagnostic> pending_;
};

// ---------------------------------------------------------------- linking
// (link.cpp)

// The patch edges a crossing of box bx lies on (bit 2 v + side), 0 if none.
int edge_mask(const PairBaker& pb, const Box& bx, const Crossing& c);
// Links the pair's accepted boxes into pieces (w.pieces); false when the
// crossings do not pair up (a diagnostic is pending on pb).
bool link_pair(PairBaker& pb, PairWork& w);

// ---------------------------------------------------------------- stages 4-5
// (regions.cpp)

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

    // Convergence regions for one run, appended to out; false on failure,
    // with failed_at() the value of u_p from which no region was proven.
    bool convergence_regions(const Run& run, std::vector<curve::ConvergenceRegion>& out);
    double failed_at() const { return failed_at_; }
    // Work so far (SHAPES_BAKE_DEBUG=6): proofs tried, Kantorovich steps taken.
    uint64_t proofs() const { return proofs_; }
    uint64_t steps() const { return steps_; }

  private:
    void narrow_start(const Run& run, double a, double b, std::array<double, 3>& s) const;
    // A region's start as the run time computes it (curve::start_at): s +
    // g (c - m), m the middle of [lo, hi] (the region's, which a proof's
    // interval lies in); g zero for a fixed start.
    struct Start {
        std::array<double, 3> s{}, g{};
        double lo = 0, hi = 0;
        bool sloped() const { return g[0] != 0 || g[1] != 0 || g[2] != 0; }
    };
    bool convergence(const Run& run, double lo, double hi, const Start& st, int depth,
                     bool tried = false);
    bool prove(const Run& run, double lo, double hi, const Start& st);
    [[gnu::noinline]] std::array<double, 3> tangent_slope(const Run& run, double c,
                                                          const std::array<double, 3>& s) const;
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
    double failed_at_ = 0;
    uint64_t proofs_ = 0, steps_ = 0;
    // convergence() gives up once proofs_ reaches this (a fixed start's
    // pieces before a slope is tried; otherwise unlimited). Measured
    // (bench/bake/README.md): with 32 the speaker keeps 12 slopes, with 128
    // three, with 512 none; wheel2 keeps its 2 with any of them.
    uint64_t proof_budget_ = UINT64_MAX;
    static constexpr uint64_t kFixedProofs = 512;
};

// Stage 4: a piece's arcs cut into runs of one common regular variable.
std::vector<Run> runs_of(const PairBaker& pb, const Piece& piece,
                         const std::vector<AcceptedBox>& boxes);

} // namespace detail
} // namespace shapes::bake
