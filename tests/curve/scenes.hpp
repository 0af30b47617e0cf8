// Hand-built CurveSets for the curve evaluator's tests and benchmark, over
// the code shapesc generates for two_spheres.shape and cross_cylinders.shape.
//
// These regions are NOT certified: the bake (runtime/bake) will prove
// convergence regions; here the parameterization and convergence regions are
// chosen from the analytic curve, and each start point is the analytic
// solution at its sub-interval's midpoint, perturbed, so Newton has real work
// to do. They are good starts, not proven ones.
//
// Each scene describes its curve analytically as u(t) (all four variables as
// functions of one curve parameter t, in long double) and every region as a
// t-interval on which its parameterizing variable is strictly monotone, so
// the exact reference for a parameter value c is u(t(c)) with t(c) found by
// bisection in long double.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "shapes/curve.hpp"

namespace shapes::test {

using U4 = std::array<long double, 4>;

struct RegionSpec {
    uint32_t curve;         // index in the scene's curve list
    uint8_t var;            // parameterizing variable
    long double t_lo, t_hi; // curve parameter range (u_var monotone on it)
    int conv;               // convergence regions to cut it into
};

struct CurveSpec {
    uint32_t pair;
    bool closed;
};

struct HandScene {
    curve::CurveSet cs;
    std::vector<RegionSpec> regions; // one per cs.regions entry
    U4 (*u_of_t)(long double);

    // The curve parameter t in region r at which u_var = c (clamped to the
    // region's t range).
    long double t_of_c(uint32_t r, long double c) const {
        const RegionSpec& s = regions[r];
        long double lo = s.t_lo, hi = s.t_hi;
        const bool increasing = u_of_t(hi)[s.var] > u_of_t(lo)[s.var];
        for (int i = 0; i < 128; ++i) {
            const long double mid = (lo + hi) / 2;
            if ((u_of_t(mid)[s.var] < c) == increasing)
                lo = mid;
            else
                hi = mid;
        }
        return (lo + hi) / 2;
    }
    U4 reference(uint32_t r, double c) const { return u_of_t(t_of_c(r, c)); }
};

// Cuts each region into `conv` sub-intervals evenly spaced in t; each start
// point is the analytic dependent values at the sub-interval's t midpoint
// plus `perturb` times a fixed pattern.
inline HandScene build_scene(const std::vector<CurveSpec>& curves,
                             const std::vector<RegionSpec>& regions, U4 (*u_of_t)(long double),
                             double scale, double perturb) {
    HandScene sc;
    sc.u_of_t = u_of_t;
    sc.cs.scale = scale;
    for (uint32_t ci = 0; ci < curves.size(); ++ci) {
        curve::Curve cv;
        cv.pair = curves[ci].pair;
        cv.closed = curves[ci].closed;
        cv.first_region = uint32_t(sc.cs.regions.size());
        for (const RegionSpec& s : regions) {
            if (s.curve != ci) continue;
            curve::ParamRegion pr;
            pr.var = s.var;
            pr.first_conv = uint32_t(sc.cs.conv.size());
            pr.conv_count = uint32_t(s.conv);
            // Sub-interval ends in c, computed once each so neighbours share them.
            std::vector<double> ends(s.conv + 1);
            for (int k = 0; k <= s.conv; ++k)
                ends[k] = double(u_of_t(s.t_lo + (s.t_hi - s.t_lo) * k / s.conv)[s.var]);
            const bool increasing = ends[s.conv] > ends[0];
            const auto dep = pr.dependent();
            constexpr double pattern[3] = {1.0, -0.7, 0.5};
            for (int m = 0; m < s.conv; ++m) {
                const int k = increasing ? m : s.conv - 1 - m; // sorted by lo
                curve::ConvergenceRegion cr;
                cr.lo = increasing ? ends[k] : ends[k + 1];
                cr.hi = increasing ? ends[k + 1] : ends[k];
                const U4 mid = u_of_t(s.t_lo + (s.t_hi - s.t_lo) * (k + 0.5L) / s.conv);
                for (int j = 0; j < 3; ++j)
                    cr.start[j] = double(mid[dep[j]]) + perturb * pattern[j];
                sc.cs.conv.push_back(cr);
            }
            pr.lo = sc.cs.conv[pr.first_conv].lo;
            pr.hi = sc.cs.conv.back().hi;
            sc.cs.regions.push_back(pr);
            sc.regions.push_back(s);
        }
        cv.region_count = uint32_t(sc.cs.regions.size()) - cv.first_region;
        sc.cs.curves.push_back(cv);
    }
    return sc;
}

// two_spheres.shape. Sphere A: P = (sin th cos a, sin th sin a, cos th),
// u = (th, a); sphere B: P = (0.8 sin ph cos b, 0.9 + 0.8 sin ph sin b,
// 0.8 cos ph), u = (ph, b), b in [0, 2 pi]. The circle: centre (0, y0, 0),
// radius rho, in the plane y = y0, t the angle psi in
// (rho cos psi, y0, rho sin psi).
namespace spheres {
inline const long double d = 0.9, rb = 0.8; // the doubles the generated code holds
inline const long double y0 = (d * d + 1 - rb * rb) / (2 * d);
inline const long double rho = std::sqrt(1 - y0 * y0);
inline const long double pi = 3.141592653589793238462643383279502884L;

inline U4 u_of_t(long double psi) {
    const long double x = rho * std::cos(psi), z = rho * std::sin(psi);
    return {std::acos(z), std::atan2(y0, x), std::acos(z / rb), std::atan2(y0 - d, x) + 2 * pi};
}

// One closed curve of pair 0, four regions, one per parameterizing variable:
// a where the circle runs across the top (z > 0), theta on the far side
// (x < 0), b across the bottom, phi on the near side.
inline HandScene scene(double perturb = 1e-3, int conv = 3) {
    return build_scene({{0, true}},
                       {{0, 1, pi / 4, 3 * pi / 4, conv},
                        {0, 0, 3 * pi / 4, 5 * pi / 4, conv},
                        {0, 3, 5 * pi / 4, 7 * pi / 4, conv},
                        {0, 2, 7 * pi / 4, 9 * pi / 4, conv}},
                       u_of_t, 1.0, perturb);
}
} // namespace spheres

// cross_cylinders.shape. Cylinder A quarter 0: P = (cos a, sin a, zA - 1),
// u = (a, zA); cylinder B quarter k (patch 14 + k, pair k):
// P = (v - 2, 0.5 sin b, -0.5 cos b) up to the 1e-17 terms of the rotation's
// rounding, u = (b, v). The curve at x > 0, t = b:
// y = 0.5 sin b, z = -0.5 cos b, x = sqrt(1 - y^2).
namespace cylinders {
inline const long double pi = 3.141592653589793238462643383279502884L;

inline U4 u_of_t(long double b) {
    const long double y = 0.5L * std::sin(b), z = -0.5L * std::cos(b);
    const long double x = std::sqrt(1 - y * y);
    return {std::atan2(y, x), z + 1, b, x + 2};
}

// The closed curve as four open pieces, one per quarter of B (pair k):
// parameterized by a on quarter 0, by zA on quarter 1, by v then b on
// quarter 2 (v turns at b = pi, so its region stops short of it), by b on
// quarter 3.
inline HandScene scene(double perturb = 1e-3, int conv = 3) {
    return build_scene({{0, false}, {1, false}, {2, false}, {3, false}},
                       {{0, 0, -pi / 4, pi / 4, conv},
                        {1, 1, pi / 4, 3 * pi / 4, conv},
                        {2, 3, 3 * pi / 4, 7 * pi / 8, conv},
                        {2, 2, 7 * pi / 8, 5 * pi / 4, conv},
                        {3, 2, 5 * pi / 4, 7 * pi / 4, conv}},
                       u_of_t, 2.0, perturb);
}
} // namespace cylinders

} // namespace shapes::test
