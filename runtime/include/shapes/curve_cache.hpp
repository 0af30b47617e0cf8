// The per-object curve point cache (paper section 5): when an object becomes
// active, fill() evaluates every curve densely once (evaluate_batch); each
// frame then reads points from the cache instead of running Newton; when the
// object goes dormant, release() gives the memory back.
//
// Sampling: parameterization region r gets
//   n_r = max(2, ceil(density * (hi - lo)) + 1)
// points, evenly spaced in its parameterizing variable over [lo, hi], both
// ends included, so `density` is points per unit of domain parameter, the
// units the tessellator measures curve edges in (paper section 5.2). Adjacent
// regions each keep their own end points (their parameterizing variables
// differ in general).
//
// Layout: structure of arrays in one allocation, seven arrays of all points
// (u0, u1, u2, u3, x, y, z) in region order (CurveSet::regions), plus one
// status byte per point and the first point of each region. A point whose
// status is not Converged (a bake bug: certified regions always converge)
// holds NaNs and is counted in the fill report; it is never silently a
// wrong point.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "shapes/curve.hpp"
#include "shapes/curve_eval.hpp"
#include "shapes/newton.hpp"

namespace shapes::curve {

struct CacheFillReport {
    size_t points = 0;
    size_t converged = 0, not_converged = 0, out_of_range = 0;
    double mean_iterations = 0; // Newton steps per converged point
    double max_residual = 0;    // |F|_2 over converged points, model units
    size_t bytes = 0;           // memory the cache holds after the fill
};

// The cached points of one parameterization region: count entries per array.
struct CachedRegion {
    const double* u[4];
    const double* p[3];
    const Status* status;
    uint32_t count;
};

class CurvePointCache {
  public:
    // A cap on one region's sample count, against a runaway density.
    static constexpr uint32_t max_region_points = 1u << 22;

    static uint32_t region_points(const ParamRegion& r, double density) {
        const double n = std::ceil(density * (r.hi - r.lo)) + 1;
        if (!(n >= 2)) return 2; // also NaN
        return n >= double(max_region_points) ? max_region_points : uint32_t(n);
    }

    // Evaluates every curve of cs; replaces whatever the cache held.
    template <PairKernel K>
    CacheFillReport fill(const CurveSet& cs, const K& kernel, double density,
                         const NewtonOptions& opt = {}) {
        release();
        first_.resize(cs.regions.size() + 1);
        size_t n = 0;
        for (size_t r = 0; r < cs.regions.size(); ++r) {
            first_[r] = n;
            n += region_points(cs.regions[r], density);
        }
        first_[cs.regions.size()] = n;
        n_ = n;
        data_.resize(7 * n);
        status_.resize(n);
        std::vector<double> c;
        CacheFillReport rep;
        uint64_t iterations = 0;
        for (uint32_t cv = 0; cv < cs.curves.size(); ++cv) {
            const Curve& curve = cs.curves[cv];
            for (uint32_t r = curve.first_region; r < curve.first_region + curve.region_count;
                 ++r) {
                const ParamRegion& pr = cs.regions[r];
                const size_t first = first_[r], count = first_[r + 1] - first;
                c.resize(count);
                for (size_t j = 0; j < count; ++j) {
                    const double t = double(j) / double(count - 1);
                    c[j] = j + 1 == count ? pr.hi : std::min(pr.hi, pr.lo + (pr.hi - pr.lo) * t);
                }
                CurvePointArrays out;
                for (int a = 0; a < 4; ++a) out.u[a] = array(a) + first;
                for (int a = 0; a < 3; ++a) out.p[a] = array(4 + a) + first;
                out.status = status_.data() + first;
                const BatchSummary s = evaluate_batch(cs, cv, r, c, out, kernel, opt);
                rep.converged += s.converged;
                rep.not_converged += s.not_converged;
                rep.out_of_range += s.out_of_range;
                iterations += s.iterations;
                rep.max_residual = std::max(rep.max_residual, s.max_residual);
            }
        }
        // Points of failed evaluations read as NaN, not as a stale guess.
        for (size_t i = 0; i < n; ++i)
            if (status_[i] != Status::Converged)
                for (int a = 0; a < 7; ++a) array(a)[i] = std::nan("");
        rep.points = n;
        rep.mean_iterations = rep.converged ? double(iterations) / double(rep.converged) : 0;
        rep.bytes = bytes();
        active_ = true;
        return rep;
    }

    // The object went dormant: free everything (the memory is returned, not
    // kept as capacity).
    void release() {
        std::vector<double>().swap(data_);
        std::vector<Status>().swap(status_);
        std::vector<size_t>().swap(first_);
        n_ = 0;
        active_ = false;
    }

    bool active() const { return active_; }
    size_t size() const { return n_; } // points held

    // Heap memory held, in bytes.
    size_t bytes() const {
        return data_.capacity() * sizeof(double) + status_.capacity() * sizeof(Status) +
               first_.capacity() * sizeof(size_t);
    }

    // The points of parameterization region r (an index into CurveSet::regions).
    CachedRegion region(uint32_t r) const {
        CachedRegion v{};
        const size_t first = first_[r];
        for (int a = 0; a < 4; ++a) v.u[a] = array(a) + first;
        for (int a = 0; a < 3; ++a) v.p[a] = array(4 + a) + first;
        v.status = status_.data() + first;
        v.count = uint32_t(first_[r + 1] - first);
        return v;
    }

  private:
    double* array(int a) { return data_.data() + size_t(a) * n_; }
    const double* array(int a) const { return data_.data() + size_t(a) * n_; }

    std::vector<double> data_; // 7 arrays of n_ doubles
    std::vector<Status> status_;
    std::vector<size_t> first_; // first point of each region; one past the end last
    size_t n_ = 0;
    bool active_ = false;
};

} // namespace shapes::curve
