// The bake (shapes/bake.hpp) on scenes with known intersection curves
// (tests/bake/*.shape, each with its curve in its opening comment;
// analytic.cpp has them in code). Per scene (bake_check.cpp):
//  1. sampled points of every convergence region lie on the analytic curve
//     to 1e-12 of the model's size, and the linked pieces form as many closed
//     curves as the analytic curve has components;
//  2. Newton from each region's stored start converges at every sample (at
//     least 10^5 random parameter values over the certified scenes), to
//     |F| <= 1e-12 of the size, to the point that Newton from the same start
//     reaches in 192-bit MPFR on the compiler's own expression graph; "did
//     not converge", "converged off the curve or outside the patches" and
//     "converged elsewhere than exact Newton" are counted apart;
//  3. the regions' arcs tile each component: no gap, no overlap (duplicate),
//     consecutive regions and linked pieces meet;
// and across scenes:
//  4. the Module's interval kernels enclose the MPFR values of F, J, the
//     second derivatives and the patch points at random points of random
//     boxes (bake.hpp does not expose the Kantorovich quantity: its
//     soundness is what check 2 tests, densely, on the stored regions);
//  5. the same scene scaled by 1e-6 and 1e6 bakes to the same regions;
//  6. the tangent scene ends, within its budgets, with Diagnostics at the
//     tangent points naming the right patches, and the pole scenes either
//     certify a correct curve or say the curve meets a singular point.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "bake_check.hpp"

namespace {

using namespace shapes;
using namespace shapes::test;

// Bakes and runs checks 1-3; returns the report.
CurveReport bake_and_check(const std::string& name, std::unique_ptr<SceneRun>* out = nullptr,
                           const bake::Options& options = {}) {
    std::unique_ptr<SceneRun> run = bake_scene(name, options);
    if (!run) return {};
    const CurveReport rep = check_curves(*run);
    print_report(*run, rep);
    if (run->an->expect == Expect::Certified) {
        EXPECT_GE(rep.random_samples, size_t(run->an->samples))
            << name << ": fewer random parameter values than the scene's share of 10^5";
    }
    if (out) *out = std::move(run);
    return rep;
}

TEST(BakeScene, SphereSphereCircle) {
    bake_and_check("spheres");
}

TEST(BakeScene, SphereSphereAcrossBothSeams) {
    bake_and_check("spheres_seam");
}

TEST(BakeScene, SphereCylinderTwoCircles) {
    bake_and_check("sphere_cylinder");
}

TEST(BakeScene, CylindersSteinmetzTwoComponents) {
    bake_and_check("cylinders");
}

TEST(BakeScene, PlaneThroughTorusTwoCircles) {
    bake_and_check("torus_box");
}

TEST(BakeScene, ConeCylinderCoaxialCircles) {
    bake_and_check("cone_cylinder");
}

TEST(BakeScene, ThinTorusCoaxialWithCylinderTwoCircles) {
    bake_and_check("groove");
}

TEST(BakeScene, ConeCylinderCoaxialAlignedEdges) {
    bake_and_check("cone_cylinder_aligned");
}

TEST(BakeScene, SideIntoCapOneClosedCurve) {
    bake_and_check("cylinder_cap");
}

TEST(BakeScene, SideIntoCapAcrossBallSeam) {
    bake_and_check("cylinder_cap_seam");
}

// A circle 1e-3 and one 1e-6 from the sphere's pole: either certified and
// right, or a Diagnostic that names the singular point; never a wrong curve.
TEST(BakeScene, CircleNearPole) {
    std::unique_ptr<SceneRun> run;
    const CurveReport rep = bake_and_check("sphere_pole", &run);
    ASSERT_TRUE(run);
    std::printf("[ sphere_pole ] outcome: %s\n",
                rep.diagnostics ? run->result.objects[0].unresolved[0].condition.c_str()
                                : "certified");
}

TEST(BakeScene, CircleVeryNearPole) {
    std::unique_ptr<SceneRun> run;
    const CurveReport rep = bake_and_check("sphere_pole_near", &run);
    ASSERT_TRUE(run);
    std::printf("[ sphere_pole_near ] outcome: %s\n",
                rep.diagnostics ? run->result.objects[0].unresolved[0].condition.c_str()
                                : "certified");
}

// Equal radii: the surfaces are tangent at (0, +-1, 0). The bake must stop
// there with Diagnostics (check 6: non-empty condition and advice, the
// tangent quarters' patch names, boxes at the tangent points) within its
// budgets, and whatever it certified elsewhere must be right.
TEST(BakeScene, CylindersTangentEndsInDiagnostics) {
    bake::Options opt;
    opt.pair_time_limit_s = 10;
    std::unique_ptr<SceneRun> run;
    const CurveReport rep = bake_and_check("cylinders_tangent", &run, opt);
    ASSERT_TRUE(run);
    ASSERT_EQ(run->result.objects.size(), 1u);
    const bake::ObjectResult& obj = run->result.objects[0];
    std::set<int> diag_pairs;
    for (const bake::Diagnostic& d : obj.unresolved) diag_pairs.insert(d.pair);
    // Each pair ends within its wall-clock limit; the pairs without a
    // tangency are quick (the different-radii scene bakes in well under it).
    const double budget =
        opt.pair_time_limit_s * double(std::max<size_t>(diag_pairs.size(), 1)) + 5;
    std::printf(
        "[ cylinders_tangent ] bake %.2f s, budget %.1f s; %zu diagnostics over %zu pairs\n",
        run->bake_s, budget, obj.unresolved.size(), diag_pairs.size());
    EXPECT_LT(run->bake_s, budget) << "the tangent scene overran the bake's time budget";
    EXPECT_LE(obj.stats.max_depth_reached, opt.max_depth) << "subdivided past max_depth";
    EXPECT_LE(obj.stats.boxes_visited, obj.stats.pairs * opt.max_boxes)
        << "visited more boxes than max_boxes allows";
    EXPECT_LE(diag_pairs.size(), 2u) << "Diagnostics on pairs other than the two tangent ones";
    EXPECT_EQ(rep.gaps, 0u);
}

// Check 5 (and checks 1-3 on the scaled scenes): the bake works on F / scale,
// so scaling the model changes its arithmetic only by the rounding of the
// scale factor's products, a relative 1e-16 that can flip only decisions on
// a knife's edge. Each flip moves one subdivision, i.e. one region more or
// less; allow 2 regions or 2%, whichever is more.
void same_regions(const std::string& base) {
    std::unique_ptr<SceneRun> r1, rs, rl;
    const CurveReport a = bake_and_check(base, &r1);
    const CurveReport s = bake_and_check(base + "_small", &rs);
    const CurveReport l = bake_and_check(base + "_large", &rl);
    ASSERT_TRUE(r1 && rs && rl);
    const auto near = [](size_t x, size_t y) {
        const double d = std::fabs(double(x) - double(y));
        return d <= std::max(2.0, 0.02 * double(std::max(x, y)));
    };
    for (const auto& [what, other] : {std::pair<const char*, const CurveReport*>{"x 1e-6", &s},
                                      std::pair<const char*, const CurveReport*>{"x 1e6", &l}}) {
        EXPECT_EQ(other->curves, a.curves) << base << " " << what << ": curves";
        EXPECT_EQ(other->diagnostics, a.diagnostics) << base << " " << what << ": diagnostics";
        EXPECT_TRUE(near(other->regions, a.regions))
            << base << " " << what << ": " << other->regions << " param regions vs " << a.regions;
        EXPECT_TRUE(near(other->conv, a.conv))
            << base << " " << what << ": " << other->conv << " convergence regions vs " << a.conv;
    }
    for (const SceneRun* r : {rs.get(), rl.get()})
        if (!r->result.objects.empty() && !r1->result.objects.empty()) {
            EXPECT_NEAR(r->result.objects[0].curves.scale / r->size,
                        r1->result.objects[0].curves.scale / r1->size, 1e-6)
                << r->an->name << ": CurveSet::scale is not the model's size";
        }
}

TEST(BakeScale, SpheresSameRegionsAt1eMinus6And1e6) {
    same_regions("spheres");
}

TEST(BakeScale, CylindersSameRegionsAt1eMinus6And1e6) {
    same_regions("cylinders");
}

TEST(BakeScale, CylinderCapSameRegionsAt1eMinus6And1e6) {
    same_regions("cylinder_cap");
}

// The certified scenes' shares of check 2's random parameter values add up
// to 10^5 (each scene test checks that it drew its share).
TEST(BakeScale, CertifiedScenesDrawAtLeast1e5Samples) {
    EXPECT_GE(certified_samples(), 100000);
}

// Check 4: the Module's interval kernels (as the bake calls them) enclose
// the exact values at points of the box. The reference is the expression
// graph in MPFR, compared exactly with the interval's double ends.
TEST(BakeModule, IntervalKernelsEncloseExactValues) {
    const char* scenes[] = {"spheres_seam",  "sphere_cylinder", "cylinders",         "torus_box",
                            "cone_cylinder", "cylinder_cap",    "cylinder_cap_large"};
    constexpr int kBoxes = 3000; // per scene
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    long boxes = 0, values = 0;
    for (const char* name : scenes) {
        const SceneCode* code = find_scene_code(name);
        ASSERT_NE(code, nullptr) << name;
        const bake::Module m = code->module();
        MpfrModel model(std::string(SHAPES_BAKE_SCENE_DIR) + "/" + name + ".shape",
                        std::string(SHAPES_SOURCE_DIR) + "/stdlib");
        ASSERT_TRUE(model.ok()) << model.errors();
        ASSERT_EQ(model.plan().pairs.size(), m.pairs.size()) << name;
        int failures = 0;
        const auto check = [&](const Interval& box, const Real& exact, const std::string& what) {
            ++values;
            if (box.lo <= box.hi && exact.cmp(box.lo) >= 0 && exact.cmp(box.hi) <= 0) return;
            if (failures++ < 10)
                ADD_FAILURE() << name << ": " << what << " = [" << box.lo << ", " << box.hi
                              << "] misses the exact value " << exact.to_double();
        };
        for (int n = 0; n < kBoxes; ++n, ++boxes) {
            const int k = int(rng() % m.pairs.size());
            const bake::PatchDesc* p[2] = {&m.patches[m.pairs[k].a], &m.patches[m.pairs[k].b]};
            Interval U[4];
            for (int j = 0; j < 4; ++j) {
                const double lo = p[j / 2]->lo[j % 2], hi = p[j / 2]->hi[j % 2];
                // Widths from 1e-6 of the domain up to all of it.
                const double w = (hi - lo) * std::pow(10.0, -6.0 * unit(rng));
                const double a = lo + (hi - lo - w) * unit(rng);
                U[j] = Interval(a, a + w);
            }
            Interval F[3], FJ_F[3], J[3][4], H[3][4][4], PA[3];
            m.kernels.pair_F_iv(k, U, F);
            m.kernels.pair_FJ_iv(k, U, FJ_F, J);
            m.kernels.pair_D2_iv(k, U, H);
            m.kernels.patch_eval_iv(m.pairs[k].a, U[0], U[1], PA);
            for (int s = 0; s < 2; ++s) {
                double u[4];
                std::array<Real, 4> ur;
                for (int j = 0; j < 4; ++j) {
                    u[j] = std::clamp(U[j].lo + (U[j].hi - U[j].lo) * unit(rng), U[j].lo, U[j].hi);
                    ur[j] = Real(u[j]);
                }
                R3 eF;
                std::array<std::array<Real, 4>, 3> eJ;
                std::array<std::array<std::array<Real, 4>, 4>, 3> eH;
                model.pair(m.pairs[k].a, m.pairs[k].b, ur, eF, eJ, &eH);
                std::string at = " of pair " + std::to_string(k) + " at u = (" +
                                 std::to_string(u[0]) + ", " + std::to_string(u[1]) + ", " +
                                 std::to_string(u[2]) + ", " + std::to_string(u[3]) + ")";
                PatchJet ja;
                model.eval(m.pairs[k].a, ur[0], ur[1], false, ja);
                for (int i = 0; i < 3; ++i) {
                    check(F[i], eF[i], "pair_F_iv F" + std::to_string(i) + at);
                    check(FJ_F[i], eF[i], "pair_FJ_iv F" + std::to_string(i) + at);
                    check(PA[i], ja.p[i], "patch_eval_iv P" + std::to_string(i) + at);
                    for (int j = 0; j < 4; ++j) {
                        check(J[i][j], eJ[i][j],
                              "pair_FJ_iv J" + std::to_string(i) + std::to_string(j) + at);
                        for (int l = 0; l < 4; ++l)
                            check(H[i][j][l], eH[i][j][l],
                                  "pair_D2_iv H" + std::to_string(i) + std::to_string(j) +
                                      std::to_string(l) + at);
                    }
                }
                // The point kernels the bake uses to find candidates: the
                // same function, to rounding (a wiring check of the Module).
                double f[3], jac[3][4], pa[3];
                m.kernels.pair_FJ(k, u, f, jac);
                m.kernels.patch_eval(m.pairs[k].a, u[0], u[1], pa);
                // Rounding is relative to the largest magnitude involved.
                double mag = 1;
                for (int i = 0; i < 3; ++i) {
                    mag = std::max({mag, std::fabs(ja.p[i].to_double()),
                                    std::fabs((ja.p[i] - eF[i]).to_double())});
                    for (int j = 0; j < 4; ++j)
                        mag = std::max(mag, std::fabs(eJ[i][j].to_double()));
                }
                for (int i = 0; i < 3; ++i) {
                    EXPECT_NEAR(f[i], eF[i].to_double(), 1e-13 * mag) << name << " pair_FJ F" << at;
                    EXPECT_NEAR(pa[i], ja.p[i].to_double(), 1e-13 * mag)
                        << name << " patch_eval" << at;
                    for (int j = 0; j < 4; ++j)
                        EXPECT_NEAR(jac[i][j], eJ[i][j].to_double(), 1e-13 * mag)
                            << name << " pair_FJ J" << i << j << at;
                }
            }
        }
    }
    std::printf("[ interval ] %ld boxes, %ld enclosures checked against MPFR\n", boxes, values);
}

} // namespace

// The checks themselves: each kind of broken CurveSet a bake could produce
// is made from a good one by hand, and the checks must report it (a check
// that cannot fail is no check).
std::vector<std::string> failures_of(const SceneRun& run) {
    testing::TestPartResultArray results;
    {
        testing::ScopedFakeTestPartResultReporter reporter(
            testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &results);
        check_curves(run);
    }
    std::vector<std::string> msgs;
    for (int i = 0; i < results.size(); ++i) msgs.push_back(results.GetTestPartResult(i).message());
    return msgs;
}

bool mentions(const std::vector<std::string>& msgs, const std::string& what) {
    for (const std::string& m : msgs)
        if (m.find(what) != std::string::npos) return true;
    return false;
}

std::string all_of(const std::vector<std::string>& msgs) {
    std::string s;
    for (const std::string& m : msgs) s += "\n  " + m.substr(0, 300);
    return s.empty() ? " (none)" : s;
}

TEST(BakeChecker, CatchesBrokenCurveSets) {
    for (const char* scene : {"spheres", "cylinders"}) {
        std::unique_ptr<SceneRun> run = bake_scene(scene);
        ASSERT_TRUE(run);
        ASSERT_EQ(run->result.objects.size(), 1u);
        Analytic few = *run->an;
        few.samples = 64; // the checks' verdicts, not their statistics, matter here
        run->an = &few;
        const curve::CurveSet good = run->result.objects[0].curves;
        ASSERT_FALSE(good.curves.empty()) << scene << ": nothing baked, nothing to break";
        // Precondition: the scene passes as baked.
        const std::vector<std::string> clean = failures_of(*run);
        ASSERT_TRUE(clean.empty()) << scene << " fails as baked:" << all_of(clean);
        curve::CurveSet& cs = run->result.objects[0].curves;
        const auto expect_caught = [&](const char* mutation, const std::string& what) {
            const std::vector<std::string> msgs = failures_of(*run);
            EXPECT_TRUE(mentions(msgs, what))
                << scene << ", " << mutation << ": expected a failure saying '" << what
                << "', got:" << all_of(msgs);
            cs = good;
        };
        // A curve baked twice.
        {
            curve::Curve copy = cs.curves[0];
            copy.first_region = uint32_t(cs.regions.size());
            for (uint32_t r = good.curves[0].first_region;
                 r < good.curves[0].first_region + good.curves[0].region_count; ++r) {
                curve::ParamRegion pr = good.regions[r];
                pr.first_conv = uint32_t(cs.conv.size());
                for (uint32_t k = 0; k < pr.conv_count; ++k)
                    cs.conv.push_back(good.conv[good.regions[r].first_conv + k]);
                cs.regions.push_back(pr);
            }
            copy.prev = copy.next = curve::no_curve;
            copy.closed = true;
            cs.curves.push_back(copy);
            expect_caught("a duplicated curve", "(duplicate)");
        }
        // A region that stops short: half of its last convergence region gone.
        {
            curve::ParamRegion& pr = cs.regions[0];
            curve::ConvergenceRegion& last = cs.conv[pr.first_conv + pr.conv_count - 1];
            last.hi = pr.hi = last.lo + (last.hi - last.lo) / 2;
            expect_caught("a shortened region", "gap in the curve");
        }
        // Convergence regions that do not tile their region.
        {
            curve::ParamRegion& pr = cs.regions[0];
            curve::ConvergenceRegion& first = cs.conv[pr.first_conv];
            first.hi = pr.conv_count > 1 ? first.hi - (first.hi - first.lo) / 4 : first.hi;
            if (pr.conv_count == 1) first.lo = pr.lo + (pr.hi - pr.lo) / 4;
            expect_caught("convergence regions with a hole", "CurveSet invariant broken");
        }
        // A start point far from the curve: whatever Newton does from there
        // (diverge, or land elsewhere) must be reported.
        {
            for (double& s : cs.conv[0].start) s += 2.5;
            const std::vector<std::string> msgs = failures_of(*run);
            EXPECT_FALSE(msgs.empty()) << scene << ": a start point moved by 2.5 went unnoticed";
            std::printf("[ checker ] %s, start point moved: %zu failures, first: %s\n", scene,
                        msgs.size(), msgs.empty() ? "-" : msgs[0].substr(0, 160).c_str());
            cs = good;
        }
        if (cs.curves.size() < 2) continue;
        // Two linked pieces unlinked: an open chain.
        {
            curve::Curve& c0 = cs.curves[0];
            if (c0.next != curve::no_curve) {
                cs.curves[c0.next].prev = curve::no_curve;
                c0.next = curve::no_curve;
                expect_caught("a broken link", "open chain");
            }
        }
        // A piece handed to another pair of the same patch a: Newton now runs
        // on a neighbouring patch b, beyond its domain.
        {
            curve::Curve& c0 = cs.curves[0];
            const bake::PairDesc mine = run->module.pairs[c0.pair];
            // The next side quarter of patch b (the second cylinder's side
            // quarters are consecutive patches, each a quarter turn on).
            for (size_t k = 0; k < run->module.pairs.size(); ++k)
                if (run->module.pairs[k].a == mine.a &&
                    run->module.pairs[k].b == (mine.b - 14 + 1) % 4 + 14)
                    c0.pair = uint32_t(k);
            ASSERT_NE(c0.pair, good.curves[0].pair) << scene << ": no neighbouring pair found";
            expect_caught("a piece on the wrong pair", "outside the pair's patch domains");
        }
    }
}
