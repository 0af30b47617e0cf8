#include "bake_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>

namespace shapes::test {

namespace {

using curve::CurvePoint;
using curve::CurveSet;
using curve::Status;

constexpr long double kPi = 3.141592653589793238462643383279502884L;
// Individual failures printed per kind; the rest are only counted.
constexpr int kPrintLimit = 8;

long double wrap_pm_pi(long double d) {
    d = std::fmod(d, 2 * kPi);
    if (d > kPi) d -= 2 * kPi;
    if (d <= -kPi) d += 2 * kPi;
    return d;
}
long double wrap2pi(long double t) {
    t = std::fmod(t, 2 * kPi);
    return t < 0 ? t + 2 * kPi : t;
}

P3 to_p3(const std::array<double, 3>& p) {
    return {p[0], p[1], p[2]};
}

long double dist(const P3& a, const P3& b) {
    long double s = 0;
    for (int i = 0; i < 3; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
    return std::sqrt(s);
}

std::string lower(std::string s) {
    for (char& ch : s) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    return s;
}

std::string fmt_u(const std::array<double, 4>& u) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "(%.17g, %.17g, %.17g, %.17g)", u[0], u[1], u[2], u[3]);
    return buf;
}
std::string fmt_p(const P3& p) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "(%.12Lg, %.12Lg, %.12Lg)", p[0], p[1], p[2]);
    return buf;
}

// A counter that prints its first kPrintLimit failures.
struct Failures {
    const char* what;
    size_t* count;
    void operator()(const std::string& msg) {
        if ((*count)++ < size_t(kPrintLimit)) ADD_FAILURE() << what << ": " << msg;
    }
};

// The distance from p to the 3D interval box B (0 inside).
long double dist_to_box(const P3& p, const Interval B[3], long double inflate) {
    long double s = 0;
    for (int i = 0; i < 3; ++i) {
        const long double lo = B[i].lo - inflate, hi = B[i].hi + inflate;
        const long double d = p[i] < lo ? lo - p[i] : (p[i] > hi ? p[i] - hi : 0);
        s += d * d;
    }
    return std::sqrt(s);
}

// ---------------------------------------------------------------- structure

// The CurveSet invariants of curve.hpp, and the links. False when sampling
// the data would not be safe.
bool check_structure(const SceneRun& run, const bake::ObjectResult& obj) {
    const CurveSet& cs = obj.curves;
    bool ok = true;
    const auto fail = [&](const std::string& msg) {
        ok = false;
        ADD_FAILURE() << run.an->name << ": CurveSet invariant broken: " << msg;
    };
    if (!(std::isfinite(cs.scale) && cs.scale > 0)) fail("scale " + std::to_string(cs.scale));
    // The bake's scale is the object's bounding box; the patches' sampled box
    // bounds the same object (interval bounds may be wider, an intersection's
    // box smaller): a factor 10 either way is a wrong unit, not slack.
    if (!(cs.scale > 0.1 * run.size && cs.scale < 10 * run.size))
        fail("scale " + std::to_string(cs.scale) + " for a model of size " +
             std::to_string(run.size));
    for (double o : cs.origin)
        if (!std::isfinite(o)) fail("origin not finite");
    std::vector<int> region_owner(cs.regions.size(), -1), conv_owner(cs.conv.size(), -1);
    for (uint32_t i = 0; i < cs.curves.size(); ++i) {
        const curve::Curve& cv = cs.curves[i];
        const std::string name = "curve " + std::to_string(i);
        if (cv.pair >= run.module.pairs.size()) {
            fail(name + ": pair " + std::to_string(cv.pair) + " out of range");
            continue;
        }
        if (run.module.pairs[cv.pair].object != obj.object) fail(name + ": pair of another object");
        if (cv.region_count == 0) fail(name + ": no regions");
        if (size_t(cv.first_region) + cv.region_count > cs.regions.size()) {
            fail(name + ": regions out of range");
            continue;
        }
        for (uint32_t r = cv.first_region; r < cv.first_region + cv.region_count; ++r) {
            if (region_owner[r] >= 0)
                fail("region " + std::to_string(r) + " in curves " +
                     std::to_string(region_owner[r]) + " and " + std::to_string(i));
            region_owner[r] = int(i);
        }
        for (uint32_t l : {cv.prev, cv.next})
            if (l != curve::no_curve && l >= cs.curves.size()) fail(name + ": link out of range");
        if (cv.next != curve::no_curve && cv.next < cs.curves.size() &&
            cs.curves[cv.next].prev != i)
            fail(name + ": next " + std::to_string(cv.next) + " whose prev is " +
                 std::to_string(cs.curves[cv.next].prev));
        if (cv.prev != curve::no_curve && cv.prev < cs.curves.size() &&
            cs.curves[cv.prev].next != i)
            fail(name + ": prev " + std::to_string(cv.prev) + " whose next is " +
                 std::to_string(cs.curves[cv.prev].next));
        if (cv.closed && (cv.prev != curve::no_curve || cv.next != curve::no_curve))
            fail(name + ": closed, yet linked to other pieces");
    }
    for (uint32_t r = 0; r < cs.regions.size(); ++r) {
        const curve::ParamRegion& pr = cs.regions[r];
        const std::string name = "region " + std::to_string(r);
        if (region_owner[r] < 0) fail(name + ": in no curve");
        if (pr.var > 3) {
            fail(name + ": var " + std::to_string(pr.var));
            continue;
        }
        if (pr.conv_count == 0 || size_t(pr.first_conv) + pr.conv_count > cs.conv.size()) {
            fail(name + ": convergence regions out of range or none");
            continue;
        }
        if (!(pr.lo < pr.hi)) fail(name + ": empty interval");
        if (cs.conv[pr.first_conv].lo != pr.lo) fail(name + ": first convergence region's lo");
        if (cs.conv[pr.first_conv + pr.conv_count - 1].hi != pr.hi)
            fail(name + ": last convergence region's hi");
        for (uint32_t k = pr.first_conv; k < pr.first_conv + pr.conv_count; ++k) {
            const curve::ConvergenceRegion& cr = cs.conv[k];
            if (conv_owner[k] >= 0)
                fail("convergence region " + std::to_string(k) + " in two regions");
            conv_owner[k] = int(r);
            if (!(cr.lo < cr.hi))
                fail("convergence region " + std::to_string(k) + ": empty [" +
                     std::to_string(cr.lo) + ", " + std::to_string(cr.hi) + "]");
            for (double s : cr.start)
                if (!std::isfinite(s))
                    fail("convergence region " + std::to_string(k) + ": start not finite");
            // A start slope is the curve's tangent in binary32 (the .shobj
            // stores it so): finite and exact in it.
            for (double g : cr.slope)
                if (!(std::isfinite(g) && double(static_cast<float>(g)) == g))
                    fail("convergence region " + std::to_string(k) + ": slope " +
                         std::to_string(g) + " not a finite binary32 value");
            // The bake rounds the start of a region at least 2^-16 of its
            // variable's domain long to binary32 before proving it, so the
            // .shobj stores it in 12 bytes (lang-spec/bake.md).
            if (region_owner[r] >= 0) {
                const auto& pair = run.module.pairs[cs.curves[size_t(region_owner[r])].pair];
                const auto& patch = run.module.patches[pr.var < 2 ? pair.a : pair.b];
                const double dom = patch.hi[pr.var % 2] - patch.lo[pr.var % 2];
                bool narrow = true;
                for (double s : cr.start) narrow &= double(static_cast<float>(s)) == s;
                if (cr.hi - cr.lo >= std::ldexp(dom, -16) && !narrow)
                    fail("convergence region " + std::to_string(k) +
                         ": start not exact in binary32 on a region of length " +
                         std::to_string(cr.hi - cr.lo));
            }
            // Where two convergence regions meet, the bake ends the first at
            // the largest float not above its proven end, when that is
            // still above its lo: the .shobj then stores the point in 4
            // bytes.
            if (k + 1 < pr.first_conv + pr.conv_count) {
                float f = static_cast<float>(cr.hi);
                if (double(f) > cr.hi) f = std::nextafter(f, -INFINITY);
                if (double(f) != cr.hi && double(f) > cr.lo)
                    fail("convergence region " + std::to_string(k) + ": ends at " +
                         std::to_string(cr.hi) + ", not at the float below it");
            }
            if (k + 1 < pr.first_conv + pr.conv_count && cs.conv[k + 1].lo != cr.hi)
                fail(name + ": convergence regions " + std::to_string(k) + " and " +
                     std::to_string(k + 1) + " do not tile (gap or overlap)");
        }
    }
    for (uint32_t k = 0; k < cs.conv.size(); ++k)
        if (conv_owner[k] < 0) fail("convergence region " + std::to_string(k) + " in no region");
    return ok;
}

// ---------------------------------------------------------------- diagnostics

// The 3D interval images of a Diagnostic's box, through patch a and patch b.
void diagnostic_images(const SceneRun& run, const bake::Diagnostic& d, Interval A[3],
                       Interval B[3]) {
    const bake::PairDesc& pd = run.module.pairs[d.pair];
    run.module.kernels.patch_eval_iv(pd.a, d.box[0], d.box[1], A);
    run.module.kernels.patch_eval_iv(pd.b, d.box[2], d.box[3], B);
}

// The exceptional points (unscaled) moved to the scaled model.
std::vector<P3> exceptional_points(const Analytic& an) {
    std::vector<P3> v;
    for (const P3& e : an.exceptional) v.push_back({e[0] * an.k, e[1] * an.k, e[2] * an.k});
    return v;
}

void check_diagnostics(const SceneRun& run, const bake::ObjectResult& obj) {
    const Analytic& an = *run.an;
    if (an.expect == Expect::Certified) {
        for (const bake::Diagnostic& d : obj.unresolved)
            ADD_FAILURE() << an.name << ": expected every curve certified, got " << d.to_string();
        return;
    }
    if (an.expect == Expect::Tangent) {
        EXPECT_FALSE(obj.unresolved.empty())
            << an.name << ": the surfaces are tangent at " << an.exceptional.size()
            << " points, where no parameterization exists, but the bake reports no Diagnostic";
    }
    const std::vector<P3> points = exceptional_points(an);
    std::vector<bool> covered(points.size(), false);
    for (const bake::Diagnostic& d : obj.unresolved) {
        const std::string what = an.name + ": " + d.to_string();
        EXPECT_FALSE(d.condition.empty()) << what << ": empty condition";
        EXPECT_FALSE(d.advice.empty()) << what << ": empty advice";
        if (d.pair < 0 || size_t(d.pair) >= run.module.pairs.size()) {
            ADD_FAILURE() << what << ": pair " << d.pair << " out of range";
            continue;
        }
        const bake::PairDesc& pd = run.module.pairs[d.pair];
        EXPECT_EQ(d.patch_a, run.module.patches[pd.a].name) << what << ": patch_a is not pair's a";
        EXPECT_EQ(d.patch_b, run.module.patches[pd.b].name) << what << ": patch_b is not pair's b";
        bool named_right = false;
        std::string allowed;
        for (const auto& [a, b] : an.diagnostic_patches) {
            allowed += " (" + run.module.patches[a].name + ", " + run.module.patches[b].name + ")";
            named_right |=
                d.patch_a == run.module.patches[a].name && d.patch_b == run.module.patches[b].name;
        }
        EXPECT_TRUE(named_right) << what << ": expected the patches to be one of" << allowed;
        if (!an.condition_words.empty()) {
            bool has_word = false;
            for (const std::string& w : an.condition_words)
                has_word |= lower(d.condition).find(w) != std::string::npos;
            EXPECT_TRUE(has_word) << what << ": the condition should name the singular point";
        }
        // Where it is: within 5% of the model's size of an exceptional point
        // (both patches' images of the box), and a tangent point inside it.
        Interval A[3], B[3];
        diagnostic_images(run, d, A, B);
        long double nearest = std::numeric_limits<long double>::infinity();
        for (size_t e = 0; e < points.size(); ++e) {
            const long double da = dist_to_box(points[e], A, kGapRel * run.size);
            const long double db = dist_to_box(points[e], B, kGapRel * run.size);
            nearest = std::min(nearest, std::max(da, db));
            if (da == 0 && db == 0) covered[e] = true;
        }
        EXPECT_LE(nearest, 0.05L * run.size)
            << what << ": the box is nowhere near the scene's exceptional points";
    }
    if (an.expect == Expect::Tangent) {
        for (size_t e = 0; e < points.size(); ++e) {
            EXPECT_TRUE(covered[e])
                << an.name << ": no Diagnostic's box contains the tangent point "
                << fmt_p(points[e]);
        }
    }
}

// ---------------------------------------------------------------- samples

struct Pt {
    double c = 0;
    bool random = false; // drawn at random (else a region end or grid point)
    CurvePoint cp;
    bool good = false; // converged onto the analytic curve, inside the domains
    int comp = -1;
    long double t = 0;
};

struct ConvSamples {
    uint32_t curve = 0, region = 0, conv = 0;
    std::vector<Pt> pts; // by c ascending, first at lo and last at hi
};

// Points per convergence region on an even grid (plus its ends), so that a
// region's arc in t is resolved even when it is the whole curve.
constexpr int kGrid = 16;

} // namespace

// ---------------------------------------------------------------- public

std::unique_ptr<SceneRun> bake_scene(const std::string& name, const bake::Options& options) {
    auto run = std::make_unique<SceneRun>();
    run->code = find_scene_code(name);
    if (!run->code) {
        ADD_FAILURE() << "no generated code for scene " << name;
        return nullptr;
    }
    run->an = &analytic(name);
    run->module = run->code->module();
    run->model =
        std::make_unique<MpfrModel>(std::string(SHAPES_BAKE_SCENE_DIR) + "/" + name + ".shape",
                                    std::string(SHAPES_SOURCE_DIR) + "/stdlib");
    if (!run->model->ok()) {
        ADD_FAILURE() << name << ": the in-process compile failed:\n" << run->model->errors();
        return nullptr;
    }
    // The reference and the code under test must describe the same patches
    // and pairs in the same order.
    const ir::Scene& sc = run->model->scene();
    const ir::Plan& plan = run->model->plan();
    if (sc.patches.size() != run->module.patches.size() ||
        plan.pairs.size() != run->module.pairs.size()) {
        ADD_FAILURE() << name << ": " << sc.patches.size() << " patches and " << plan.pairs.size()
                      << " pairs in-process, " << run->module.patches.size() << " and "
                      << run->module.pairs.size() << " in the generated code";
        return nullptr;
    }
    for (size_t i = 0; i < sc.patches.size(); ++i)
        if (sc.patches[i].name != run->module.patches[i].name) {
            ADD_FAILURE() << name << ": patch " << i << " is " << sc.patches[i].name
                          << " in-process, " << run->module.patches[i].name << " generated";
            return nullptr;
        }
    for (size_t k = 0; k < plan.pairs.size(); ++k)
        if (plan.pairs[k].a != run->module.pairs[k].a ||
            plan.pairs[k].b != run->module.pairs[k].b) {
            ADD_FAILURE() << name << ": pair " << k << " differs in-process and generated";
            return nullptr;
        }
    // The model's size: the largest side of the bounding box of its patches,
    // sampled (independent of the bake's own bounds).
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < run->module.patches.size(); ++i) {
        const bake::PatchDesc& p = run->module.patches[i];
        constexpr int n = 32;
        for (int a = 0; a <= n; ++a)
            for (int b = 0; b <= n; ++b) {
                double P[3];
                run->module.kernels.patch_eval(int(i), p.lo[0] + (p.hi[0] - p.lo[0]) * a / n,
                                               p.lo[1] + (p.hi[1] - p.lo[1]) * b / n, P);
                for (int j = 0; j < 3; ++j)
                    lo[j] = std::min(lo[j], P[j]), hi[j] = std::max(hi[j], P[j]);
            }
    }
    run->size = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    run->options = options;
    const auto t0 = std::chrono::steady_clock::now();
    run->result = bake::bake(run->module, options);
    run->bake_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return run;
}

CurveReport check_curves(const SceneRun& run) {
    CurveReport rep;
    const Analytic& an = *run.an;
    if (run.result.objects.size() != 1) {
        ADD_FAILURE() << an.name << ": " << run.result.objects.size()
                      << " objects in the result, expected 1";
        return rep;
    }
    const bake::ObjectResult& obj = run.result.objects[0];
    const CurveSet& cs = obj.curves;
    rep.curves = cs.curves.size();
    rep.regions = cs.regions.size();
    rep.conv = cs.conv.size();
    rep.diagnostics = obj.unresolved.size();
    rep.structure_ok = check_structure(run, obj);
    check_diagnostics(run, obj);
    if (!rep.structure_ok) return rep;
    // The bake's own measurement after the fact (Stats).
    EXPECT_EQ(obj.stats.newton_failures, 0u)
        << an.name << ": the bake's own Newton samples failed " << obj.stats.newton_failures
        << " times out of " << obj.stats.newton_samples;

    const bool may_have_gaps = an.expect != Expect::Certified && !obj.unresolved.empty();
    const double size = run.size;
    const double tol = kRel * size;
    const double newton_tol = curve::absolute_tolerance(cs, curve::NewtonOptions{});

    Failures f_nc{"did not converge (double Newton from the stored start)", &rep.not_converged};
    Failures f_off{"converged to a point off the analytic curve (wrong root)", &rep.off_curve};
    Failures f_dom{"converged outside the pair's patch domains (wrong root)", &rep.outside_domain};
    Failures f_exact{"exact (MPFR) Newton from the stored start does not converge: the region is "
                     "not a convergence region",
                     &rep.exact_not_converged};
    Failures f_diff{"double and exact Newton from the same start reach different points",
                    &rep.different_root};
    Failures f_jump{"a convergence region's points are not one monotone arc of one component "
                    "(wrong root inside the region)",
                    &rep.jumps};
    Failures f_eval{"curve::evaluate disagrees with Newton from the region's start",
                    &rep.evaluate_mismatch};

    std::mt19937_64 rng(std::hash<std::string>{}(an.name));
    const int per_conv =
        std::max<int>(4, int((an.samples + std::max<size_t>(cs.conv.size(), 1) - 1) /
                             std::max<size_t>(cs.conv.size(), 1)));
    std::vector<ConvSamples> all;
    uint64_t iterations = 0;
    size_t converged = 0;
    for (uint32_t ci = 0; ci < cs.curves.size(); ++ci) {
        const curve::Curve& cv = cs.curves[ci];
        const bake::PairDesc& pd = run.module.pairs[cv.pair];
        const bake::PatchDesc* pa[2] = {&run.module.patches[pd.a], &run.module.patches[pd.b]};
        for (uint32_t r = cv.first_region; r < cv.first_region + cv.region_count; ++r) {
            const curve::ParamRegion& pr = cs.regions[r];
            const auto dep = pr.dependent();
            for (uint32_t k = pr.first_conv; k < pr.first_conv + pr.conv_count; ++k) {
                const curve::ConvergenceRegion& cr = cs.conv[k];
                ConvSamples s{ci, r, k, {}};
                for (int g = 0; g <= kGrid; ++g) {
                    Pt p;
                    p.c = g == kGrid ? cr.hi : cr.lo + (cr.hi - cr.lo) * g / kGrid;
                    s.pts.push_back(p);
                }
                std::uniform_real_distribution<double> d(cr.lo, cr.hi);
                for (int j = 0; j < per_conv; ++j) {
                    Pt p;
                    p.c = d(rng);
                    p.random = true;
                    s.pts.push_back(p);
                }
                std::stable_sort(s.pts.begin(), s.pts.end(),
                                 [](const Pt& a, const Pt& b) { return a.c < b.c; });
                for (Pt& p : s.pts) {
                    ++rep.samples;
                    rep.random_samples += p.random;
                    char where[200];
                    std::snprintf(
                        where, sizeof where,
                        "%s curve %u (pair %u) region %u (var u%d) conv %u [%.17g, %.17g] "
                        "c = %.17g",
                        an.name.c_str(), ci, cv.pair, r, pr.var, k, cr.lo, cr.hi, p.c);
                    // The run time's start for c (the stored start, moved
                    // along its slope where the region has one).
                    double x0[3];
                    curve::start_at(cr, p.c, x0);
                    const std::array<double, 3> start{x0[0], x0[1], x0[2]};
                    p.cp = run.code->newton(cv.pair, pr.var, p.c, start, newton_tol, 12);
                    if (p.cp.status != Status::Converged) {
                        f_nc(std::string(where) + ": " + std::to_string(p.cp.iterations) +
                             " steps, |F| = " + std::to_string(p.cp.residual) + ", last u " +
                             fmt_u(p.cp.u));
                        continue;
                    }
                    ++converged;
                    iterations += p.cp.iterations;
                    rep.max_iterations = std::max(rep.max_iterations, p.cp.iterations);
                    rep.max_residual_rel = std::max(rep.max_residual_rel, p.cp.residual / size);
                    const P3 pt = to_p3(p.cp.p);
                    const double off = double(an.off_scaled(pt)) / size;
                    rep.max_off_rel = std::max(rep.max_off_rel, off);
                    bool good = true;
                    if (p.cp.residual > tol) {
                        f_off(std::string(where) + ": |F| = " + std::to_string(p.cp.residual) +
                              " above " + std::to_string(tol));
                        good = false;
                    }
                    if (!(off <= kRel)) {
                        char msg[160];
                        std::snprintf(msg, sizeof msg, ": point %s is %.3g (relative) off",
                                      fmt_p(pt).c_str(), off);
                        f_off(std::string(where) + msg + ", u " + fmt_u(p.cp.u));
                        good = false;
                    }
                    for (int j = 0; j < 4; ++j) {
                        const bake::PatchDesc& pdj = *pa[j / 2];
                        if (pdj.periodic[j % 2]) continue;
                        const double w = pdj.hi[j % 2] - pdj.lo[j % 2];
                        if (p.cp.u[j] < pdj.lo[j % 2] - kGapRel * w ||
                            p.cp.u[j] > pdj.hi[j % 2] + kGapRel * w) {
                            f_dom(std::string(where) + ": u" + std::to_string(j) + " = " +
                                  std::to_string(p.cp.u[j]) + " outside [" +
                                  std::to_string(pdj.lo[j % 2]) + ", " +
                                  std::to_string(pdj.hi[j % 2]) + "] of " + pdj.name);
                            good = false;
                        }
                    }
                    // Exact Newton from the same start: the certified iteration
                    // in (nearly) exact arithmetic.
                    std::array<Real, 4> u;
                    u[pr.var] = Real(p.c);
                    for (int j = 0; j < 3; ++j) u[dep[j]] = Real(start[j]);
                    if (!run.model->newton(pd.a, pd.b, pr.var, u)) {
                        f_exact(where);
                        good = false;
                    } else {
                        PatchJet jet;
                        run.model->eval(pd.a, u[0], u[1], false, jet);
                        const P3 exact{jet.p[0].to_ld(), jet.p[1].to_ld(), jet.p[2].to_ld()};
                        const double dd = double(dist(exact, pt)) / size;
                        rep.max_exact_dist_rel = std::max(rep.max_exact_dist_rel, dd);
                        if (!(dd <= kRel)) {
                            char msg[200];
                            std::snprintf(msg, sizeof msg,
                                          ": double %s, exact %s, %.3g apart (relative)",
                                          fmt_p(pt).c_str(), fmt_p(exact).c_str(), dd);
                            f_diff(where + std::string(msg));
                            good = false;
                        }
                    }
                    // The run-time look-up lands in this region and runs the
                    // same iteration (c strictly inside, or at its own lo).
                    if (p.random && p.c < cr.hi) {
                        const CurvePoint e = run.code->evaluate(cs, ci, r, p.c);
                        if (e.status != Status::Converged || e.p != p.cp.p) f_eval(where);
                    }
                    if (good) {
                        p.good = true;
                        p.comp = an.component_scaled(pt);
                        p.t = an.param_scaled(pt);
                    }
                }
                all.push_back(std::move(s));
            }
        }
    }
    rep.mean_iterations = converged ? double(iterations) / double(converged) : 0;

    // ------------------------------------------------ check 3: arcs, gaps, links
    struct Arc {
        long double a, b; // a in [0, 2 pi), b >= a
        size_t s;         // index into all
    };
    std::vector<std::vector<Arc>> arcs(an.components);
    std::vector<std::set<int>> curve_comps(cs.curves.size());
    for (size_t si = 0; si < all.size(); ++si) {
        const ConvSamples& s = all[si];
        bool all_good = true;
        for (const Pt& p : s.pts) all_good &= p.good;
        if (!all_good) continue; // counted above
        std::set<int> comps;
        for (const Pt& p : s.pts) comps.insert(p.comp);
        curve_comps[s.curve].insert(comps.begin(), comps.end());
        char where[160];
        std::snprintf(where, sizeof where, "%s curve %u region %u conv %u [%.17g, %.17g]",
                      an.name.c_str(), s.curve, s.region, s.conv, cs.conv[s.conv].lo,
                      cs.conv[s.conv].hi);
        if (comps.size() != 1) {
            f_jump(std::string(where) + ": points on " + std::to_string(comps.size()) +
                   " components");
            continue;
        }
        long double len = 0;
        int up = 0, down = 0;
        for (size_t j = 0; j + 1 < s.pts.size(); ++j) {
            const long double d = wrap_pm_pi(s.pts[j + 1].t - s.pts[j].t);
            len += d;
            up += d > 1e-13L;
            down += d < -1e-13L;
        }
        if (up && down) {
            f_jump(std::string(where) + ": t goes both ways (" + std::to_string(up) + " up, " +
                   std::to_string(down) + " down)");
            continue;
        }
        const long double t0 = s.pts.front().t;
        Arc arc;
        arc.a = wrap2pi(len >= 0 ? t0 : t0 + len);
        arc.b = arc.a + std::fabs(len);
        arc.s = si;
        arcs[*comps.begin()].push_back(arc);
    }
    const auto arc_name = [&](const Arc& a) {
        const ConvSamples& s = all[a.s];
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "curve %u (pair %u) region %u conv %u, t in [%.12Lg, %.12Lg]", s.curve,
                      cs.curves[s.curve].pair, s.region, s.conv, a.a, a.b);
        return std::string(buf);
    };
    std::vector<long double> exc_t;
    for (const P3& e : an.exceptional) exc_t.push_back(an.param(e));
    const auto gap_allowed = [&](long double a, long double b) {
        if (!may_have_gaps) return false;
        for (long double t : exc_t)
            for (long double s : {t, t + 2 * kPi})
                if (s >= a && s <= b) return true;
        return false;
    };
    Failures f_gap{"gap in the curve", &rep.gaps};
    // A gap around an exceptional point must lie in pairs that report a
    // Diagnostic: a pair that reports none has no excuse to miss its curve.
    std::set<std::pair<int, int>> unresolved_pairs;
    for (const bake::Diagnostic& d : obj.unresolved)
        if (d.pair >= 0 && size_t(d.pair) < run.module.pairs.size())
            unresolved_pairs.insert({run.module.pairs[d.pair].a, run.module.pairs[d.pair].b});
    const auto explain_gap = [&](int comp, long double a, long double b) {
        if (!an.patches_at) return;
        constexpr int n = 64;
        for (int i = 0; i < n; ++i) {
            const long double t = a + (b - a) * (i + 0.5L) / n;
            const auto [pa, pb] = an.patches_at(comp, wrap2pi(t));
            if (unresolved_pairs.count({pa, pb})) continue;
            f_gap(an.name + " component " + std::to_string(comp) + ": the gap t in (" +
                  std::to_string(double(a)) + ", " + std::to_string(double(b)) +
                  ") around an exceptional point reaches t = " + std::to_string(double(t)) +
                  ", on " + run.module.patches[pa].name + " x " + run.module.patches[pb].name +
                  ", a pair without a Diagnostic: its curve is missing");
            return;
        }
    };
    Failures f_overlap{"two convergence regions cover the same points (duplicate)", &rep.overlaps};
    for (int comp = 0; comp < an.components; ++comp) {
        std::vector<Arc>& v = arcs[comp];
        std::sort(v.begin(), v.end(), [](const Arc& x, const Arc& y) { return x.a < y.a; });
        const std::string cname = an.name + " component " + std::to_string(comp);
        if (v.empty()) {
            if (gap_allowed(0, 2 * kPi)) {
                ++rep.allowed_gaps;
                explain_gap(comp, 0, 2 * kPi);
            } else {
                f_gap(cname + ": no curve at all");
            }
            continue;
        }
        std::vector<std::pair<long double, long double>> gaps_found;
        long double end = v[0].b;
        size_t end_arc = 0;
        for (size_t i = 1; i <= v.size(); ++i) {
            const bool wrap = i == v.size();
            const long double a = wrap ? v[0].a + 2 * kPi : v[i].a;
            const size_t ai = wrap ? 0 : i;
            if (a > end + kGapRel) {
                rep.max_gap = std::max(rep.max_gap, double(a - end));
                gaps_found.push_back({end, a});
                if (gap_allowed(end, a)) {
                    ++rep.allowed_gaps;
                    explain_gap(comp, end, a);
                } else
                    f_gap(cname + ": t in (" + std::to_string(double(end)) + ", " +
                          std::to_string(double(a)) + ") between " + arc_name(v[end_arc]) +
                          " and " + arc_name(v[ai]));
            } else if (a < end - kGapRel) {
                rep.max_overlap = std::max(rep.max_overlap, double(end - a));
                f_overlap(cname + ": " + arc_name(v[end_arc]) + " and " + arc_name(v[ai]) +
                          " overlap by " + std::to_string(double(end - a)) + " rad");
            } else {
                rep.max_gap = std::max(rep.max_gap, double(std::max(a - end, 0.0L)));
                rep.max_overlap = std::max(rep.max_overlap, double(std::max(end - a, 0.0L)));
            }
            if (!wrap && v[i].b > end) end = v[i].b, end_arc = i;
        }
        // A tangent point cannot be certified: it must sit in a gap.
        if (an.expect == Expect::Tangent)
            for (long double t : exc_t) {
                bool in_gap = false;
                for (const auto& [a, b] : gaps_found)
                    for (long double s : {t, t + 2 * kPi}) in_gap |= s >= a && s <= b;
                EXPECT_TRUE(in_gap)
                    << cname << ": certified curve through the tangent point at t = " << double(t)
                    << ", where F's Jacobian is singular";
            }
    }

    // Links: every piece on one component; consecutive regions of a piece,
    // and linked pieces, meet; cycles and chains.
    const auto region_ends = [&](uint32_t r) {
        std::vector<P3> ends;
        for (const ConvSamples& s : all)
            if (s.region == r) {
                if (s.conv == cs.regions[r].first_conv && s.pts.front().good)
                    ends.push_back(to_p3(s.pts.front().cp.p));
                if (s.conv == cs.regions[r].first_conv + cs.regions[r].conv_count - 1 &&
                    s.pts.back().good)
                    ends.push_back(to_p3(s.pts.back().cp.p));
            }
        return ends;
    };
    const auto meet = [&](const std::vector<P3>& x, const std::vector<P3>& y) {
        long double best = std::numeric_limits<long double>::infinity();
        for (const P3& a : x)
            for (const P3& b : y) best = std::min(best, dist(a, b));
        return best;
    };
    const long double meet_tol = kGapRel * size;
    for (uint32_t ci = 0; ci < cs.curves.size(); ++ci) {
        const curve::Curve& cv = cs.curves[ci];
        if (curve_comps[ci].size() > 1)
            ADD_FAILURE() << an.name << ": curve " << ci << " has points on "
                          << curve_comps[ci].size() << " components";
        for (uint32_t r = cv.first_region; r + 1 < cv.first_region + cv.region_count; ++r) {
            const long double m = meet(region_ends(r), region_ends(r + 1));
            EXPECT_LE(m, meet_tol)
                << an.name << ": curve " << ci << ": regions " << r << " and " << r + 1
                << " are consecutive but do not meet (" << double(m) << " apart)";
        }
        if (cv.closed) {
            const uint32_t first = cv.first_region, last = cv.first_region + cv.region_count - 1;
            std::vector<P3> ef = region_ends(first), el = region_ends(last);
            long double m;
            if (first == last) {
                m = ef.size() == 2 ? dist(ef[0], ef[1])
                                   : std::numeric_limits<long double>::infinity();
            } else {
                m = meet(ef, el);
            }
            EXPECT_LE(m, meet_tol)
                << an.name << ": curve " << ci
                << " is marked closed but does not return to its start (" << double(m) << " apart)";
        }
        if (cv.next != curve::no_curve && cv.next < cs.curves.size()) {
            const curve::Curve& nx = cs.curves[cv.next];
            std::vector<P3> mine = region_ends(cv.first_region),
                            theirs = region_ends(nx.first_region);
            for (const P3& p : region_ends(cv.first_region + cv.region_count - 1))
                mine.push_back(p);
            for (const P3& p : region_ends(nx.first_region + nx.region_count - 1))
                theirs.push_back(p);
            const long double m = meet(mine, theirs);
            EXPECT_LE(m, meet_tol) << an.name << ": curve " << ci << " links to curve " << cv.next
                                   << " but they do not meet (" << double(m) << " apart)";
        }
    }
    std::vector<bool> seen(cs.curves.size(), false);
    std::vector<int> cycles_per_comp(an.components, 0);
    for (uint32_t ci = 0; ci < cs.curves.size(); ++ci) {
        if (seen[ci]) continue;
        // Walk back to a chain's start (or once around a cycle).
        uint32_t start = ci;
        size_t guard = 0;
        while (cs.curves[start].prev != curve::no_curve && cs.curves[start].prev != ci &&
               guard++ < cs.curves.size())
            start = cs.curves[start].prev;
        std::vector<uint32_t> members;
        uint32_t at = start;
        bool cycle = false;
        for (guard = 0; guard <= cs.curves.size(); ++guard) {
            members.push_back(at);
            seen[at] = true;
            const uint32_t nx = cs.curves[at].next;
            if (cs.curves[at].closed) {
                cycle = true;
                break;
            }
            if (nx == curve::no_curve) break;
            if (nx == start) {
                cycle = true;
                break;
            }
            at = nx;
        }
        std::set<int> comps;
        for (uint32_t m : members) comps.insert(curve_comps[m].begin(), curve_comps[m].end());
        std::string list;
        for (uint32_t m : members) list += " " + std::to_string(m);
        if (comps.size() > 1)
            ADD_FAILURE() << an.name << ": the pieces" << list << " are linked but lie on "
                          << comps.size() << " different components";
        if (cycle) {
            ++rep.cycles;
            if (comps.size() == 1) ++cycles_per_comp[*comps.begin()];
        } else {
            ++rep.open_chains;
            if (!may_have_gaps)
                ADD_FAILURE() << an.name << ": the pieces" << list
                              << " form an open chain, but every curve of these closed solids "
                                 "is closed (an open end is allowed only at a tangency or a "
                                 "singular point that the bake reports)";
        }
    }
    if (!may_have_gaps) {
        EXPECT_EQ(rep.cycles, size_t(an.components))
            << an.name << ": closed curves (cycles of linked pieces) found vs analytic components";
        for (int comp = 0; comp < an.components; ++comp)
            EXPECT_EQ(cycles_per_comp[comp], 1)
                << an.name << ": component " << comp << " should be exactly one closed curve";
    }
    return rep;
}

void print_report(const SceneRun& run, const CurveReport& rep) {
    const auto& st = run.result.objects.empty() ? bake::Stats{} : run.result.objects[0].stats;
    std::printf("[ %s ] bake %.3f s (cull %.3f, param %.3f, conv %.3f); %zu pairs, %zu culled, "
                "%zu with curves; boxes %llu visited, %llu accepted, %llu false, depth %d\n",
                run.an->name.c_str(), run.bake_s, st.t_cull_s, st.t_param_s, st.t_conv_s, st.pairs,
                st.pairs_culled, st.pairs_with_curves, (unsigned long long)st.boxes_visited,
                (unsigned long long)st.boxes_accepted, (unsigned long long)st.false_boxes,
                st.max_depth_reached);
    std::printf("[ %s ] %zu curves (%zu cycles, %zu open), %zu param regions, %zu conv regions, "
                "%zu diagnostics; %zu samples (%zu random): %zu not converged, %zu off curve, "
                "%zu outside domain, %zu exact-not-converged, %zu different root, %zu jumps, %zu "
                "evaluate mismatches; Newton %.2f steps mean, %u max; max |F| %.2g, off %.2g, "
                "vs exact %.2g (relative); gaps %zu (+%zu allowed), overlaps %zu, max gap %.2g, "
                "max overlap %.2g rad\n",
                run.an->name.c_str(), rep.curves, rep.cycles, rep.open_chains, rep.regions,
                rep.conv, rep.diagnostics, rep.samples, rep.random_samples, rep.not_converged,
                rep.off_curve, rep.outside_domain, rep.exact_not_converged, rep.different_root,
                rep.jumps, rep.evaluate_mismatch, rep.mean_iterations, rep.max_iterations,
                rep.max_residual_rel, rep.max_off_rel, rep.max_exact_dist_rel, rep.gaps,
                rep.allowed_gaps, rep.overlaps, rep.max_gap, rep.max_overlap);
    if (!run.result.objects.empty())
        for (const bake::Diagnostic& d : run.result.objects[0].unresolved)
            std::printf("[ %s ] diagnostic: %s\n", run.an->name.c_str(), d.to_string().c_str());
}

} // namespace shapes::test
