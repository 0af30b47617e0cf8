// The per-object curve point cache (shapes/curve_cache.hpp) on the hand-built
// (uncertified) scenes of scenes.hpp: what fill() samples, that every cached
// point is the evaluator's point, the memory it reports, and that release()
// gives it back.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>

#include "cross_cylinders.hpp"
#include "scenes.hpp"
#include "shapes/curve_cache.hpp"
#include "two_spheres.hpp"

namespace {

using namespace shapes::curve;
namespace sg = shapes_gen::two_spheres;
namespace cg = shapes_gen::cross;

template <class Kernel>
void check_cache(const shapes::test::HandScene& sc, const Kernel& kernel, double density,
                 const char* what) {
    const CurveSet& cs = sc.cs;
    CurvePointCache cache;
    EXPECT_FALSE(cache.active());
    EXPECT_EQ(cache.bytes(), 0u);
    const CacheFillReport rep = cache.fill(cs, kernel, density);
    ASSERT_TRUE(cache.active());
    size_t want = 0;
    for (const ParamRegion& r : cs.regions) want += CurvePointCache::region_points(r, density);
    EXPECT_EQ(rep.points, want);
    EXPECT_EQ(cache.size(), want);
    EXPECT_EQ(rep.converged, want);
    EXPECT_EQ(rep.not_converged + rep.out_of_range, 0u);
    EXPECT_LE(rep.max_residual, 1e-12 * cs.scale);
    // Seven doubles and a status byte per point, and the region index.
    const size_t floor = want * (7 * sizeof(double) + 1) + (cs.regions.size() + 1) * sizeof(size_t);
    EXPECT_GE(rep.bytes, floor);
    EXPECT_LE(rep.bytes, floor + 64);
    EXPECT_EQ(rep.bytes, cache.bytes());
    std::printf("%s: density %g -> %zu points, %zu bytes (%.1f per point), %.2f Newton steps per "
                "point, max |F| %.2e\n",
                what, density, rep.points, rep.bytes, double(rep.bytes) / double(rep.points),
                rep.mean_iterations, rep.max_residual);
    // Every point is the evaluator's point at its parameter value; the ends
    // of each region are sampled exactly.
    for (uint32_t cv = 0; cv < cs.curves.size(); ++cv) {
        for (uint32_t r = cs.curves[cv].first_region;
             r < cs.curves[cv].first_region + cs.curves[cv].region_count; ++r) {
            const CachedRegion v = cache.region(r);
            const ParamRegion& pr = cs.regions[r];
            ASSERT_EQ(v.count, CurvePointCache::region_points(pr, density));
            EXPECT_EQ(v.u[pr.var][0], pr.lo);
            EXPECT_EQ(v.u[pr.var][v.count - 1], pr.hi);
            for (uint32_t i = 0; i < v.count; ++i) {
                ASSERT_EQ(v.status[i], Status::Converged);
                if (i > 0) {
                    EXPECT_GT(v.u[pr.var][i], v.u[pr.var][i - 1]);
                }
                const CurvePoint p = evaluate(cs, cv, r, v.u[pr.var][i], kernel);
                for (int j = 0; j < 4; ++j)
                    ASSERT_EQ(std::bit_cast<uint64_t>(v.u[j][i]), std::bit_cast<uint64_t>(p.u[j]));
                for (int j = 0; j < 3; ++j)
                    ASSERT_EQ(std::bit_cast<uint64_t>(v.p[j][i]), std::bit_cast<uint64_t>(p.p[j]));
            }
        }
    }
    cache.release();
    EXPECT_FALSE(cache.active());
    EXPECT_EQ(cache.size(), 0u);
    EXPECT_EQ(cache.bytes(), 0u);
    // Active again: the same points.
    const CacheFillReport again = cache.fill(cs, kernel, density);
    EXPECT_EQ(again.points, rep.points);
    EXPECT_EQ(again.bytes, rep.bytes);
}

TEST(CurveCache, SphereSphere) {
    check_cache(shapes::test::spheres::scene(),
                GeneratedKernel<sg::pairs, sg::patches, sg::pair_FJ>{}, 64, "sphere-sphere");
}

TEST(CurveCache, Cylinders) {
    check_cache(shapes::test::cylinders::scene(),
                GeneratedKernel<cg::pairs, cg::patches, cg::pair_FJ>{}, 64, "cylinders");
}

TEST(CurveCache, SampleCounts) {
    ParamRegion r{0, 1.0, 2.0, 0, 1};
    EXPECT_EQ(CurvePointCache::region_points(r, 0), 2u);
    EXPECT_EQ(CurvePointCache::region_points(r, -5), 2u);
    EXPECT_EQ(CurvePointCache::region_points(r, std::nan("")), 2u);
    EXPECT_EQ(CurvePointCache::region_points(r, 10), 11u);
    EXPECT_EQ(CurvePointCache::region_points(r, 10.5), 12u);
    EXPECT_EQ(CurvePointCache::region_points(r, 1e300), CurvePointCache::max_region_points);
}

// A failed point is flagged and holds NaNs, and the report counts it.
TEST(CurveCache, FailuresAreFlagged) {
    shapes::test::HandScene sc = shapes::test::spheres::scene();
    sc.cs.conv[4].start = {std::nan(""), 0.0, 0.0}; // region 1, second sub-interval
    CurvePointCache cache;
    const CacheFillReport rep =
        cache.fill(sc.cs, GeneratedKernel<sg::pairs, sg::patches, sg::pair_FJ>{}, 64);
    EXPECT_GT(rep.not_converged, 0u);
    EXPECT_EQ(rep.converged + rep.not_converged, rep.points);
    const CachedRegion v = cache.region(1);
    size_t flagged = 0;
    for (uint32_t i = 0; i < v.count; ++i)
        if (v.status[i] != Status::Converged) {
            ++flagged;
            EXPECT_TRUE(std::isnan(v.p[0][i]) && std::isnan(v.u[0][i]));
        }
    EXPECT_EQ(flagged, rep.not_converged);
}

} // namespace
