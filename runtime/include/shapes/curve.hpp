// The baked representation of CSG intersection curves (paper section 4.1):
// what the bake writes, the .shobj stores and the run-time Newton evaluator
// reads. Standard library only.
//
// A curve of CSG pair k lives in the 4D space u = (u0, u1, u2, u3), where
// (u0, u1) are patch a's parameters and (u2, u3) patch b's, and
// F(u) = f_a(u0, u1) - f_b(u2, u3) = 0 (the generated pair_F / pair_FJ).
// It is cut into parameterization regions, each parameterized by one
// variable u_var over [lo, hi]; each region is cut into convergence regions
// over sub-intervals of [lo, hi], each with a start point for the three
// dependent variables, from which plain Newton iteration (paper eq. 10) is
// proven to converge to the unique curve point for every parameter value in
// the sub-interval.
//
// Invariants:
//  - a ParamRegion's convergence regions are contiguous in `conv`, sorted by
//    lo, and tile [lo, hi] without gaps (each one's hi is the next one's lo);
//  - a Curve's parameterization regions are contiguous in `regions`, in
//    order along the curve;
//  - `dependent` lists the three variables other than `var`, ascending, and
//    ConvergenceRegion::start is in that order.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace shapes::curve {

struct ConvergenceRegion {
    double lo = 0, hi = 0;         // sub-interval of the parameterizing variable
    std::array<double, 3> start{}; // start values of the dependent variables
    // The start's first-order term: Newton starts at start + slope (c - m),
    // m = 0.5 lo + 0.5 hi (start_at). Zero for most regions (the start is
    // then the same bits for every c); the bake stores one where the curve's
    // tangent lets one proof cover a region that a fixed start could only
    // cover in many pieces, or not at all.
    std::array<double, 3> slope{};
};

// Newton's start for parameter value c in region r: x_n = start_n + slope_n
// (c - m), m = 0.5 lo + 0.5 hi, in double. The bake's proof allows for the
// rounding of each operation (and for a fused multiply-add, which rounds
// less). Without a slope, the start itself: the branch costs the batch less
// than the arithmetic (bench/curve/README.md: 5% against 27% of its points
// per second).
inline void start_at(const ConvergenceRegion& r, double c, double x[3]) {
    if (r.slope[0] == 0 && r.slope[1] == 0 && r.slope[2] == 0) {
        x[0] = r.start[0], x[1] = r.start[1], x[2] = r.start[2];
        return;
    }
    const double t = c - (0.5 * r.lo + 0.5 * r.hi);
    for (int n = 0; n < 3; ++n) {
        const double d = r.slope[n] * t;
        x[n] = r.start[n] + d;
    }
}

struct ParamRegion {
    uint8_t var = 0;                         // parameterizing variable, 0..3
    double lo = 0, hi = 0;                   // its interval
    uint32_t first_conv = 0, conv_count = 0; // range in CurveSet::conv
    std::array<uint8_t, 3> dependent() const {
        std::array<uint8_t, 3> d{};
        int n = 0;
        for (uint8_t i = 0; i < 4; ++i)
            if (i != var) d[n++] = i;
        return d;
    }
};

inline constexpr uint32_t no_curve = 0xffffffffu;

// One piece of an intersection curve within one CSG pair. A curve that leaves
// patch a (or b) through a domain edge glued to another patch of the same
// solid continues as another piece, of another pair: `prev` and `next` link
// the pieces of one closed curve (or of one that ends on the solid's
// boundary). A piece that crosses a periodic seam of its own patches stays
// one piece (its regions continue on the other side of the seam).
struct Curve {
    uint32_t pair = 0; // CSG pair index in the generated code's pair table
    uint32_t first_region = 0, region_count = 0; // range in CurveSet::regions
    bool closed = false;                         // the piece returns to its own start
    uint32_t prev = no_curve, next = no_curve;   // the pieces before and after this one
};

struct CurveSet {
    // Model coordinates are (x - origin) / scale during the bake, so that its
    // tolerances mean the same for a 1e-6 and a 1e6 sized model.
    double scale = 1.0;
    std::array<double, 3> origin{};
    std::vector<Curve> curves;
    std::vector<ParamRegion> regions;
    std::vector<ConvergenceRegion> conv;
};

} // namespace shapes::curve
