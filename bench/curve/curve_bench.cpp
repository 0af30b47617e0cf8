// Curve points per second on one core: the run-time Newton evaluator
// (shapes/curve_eval.hpp), one point at a time and in lockstep batches,
// against Ceres' TinySolver solving the same systems from the same start
// points to the same accuracy, in one run; prints each and the ratios.
//
// Workload: the hand-built (uncertified) CurveSets of tests/curve/scenes.hpp
// over the code shapesc generates for two_spheres.shape and
// cross_cylinders.shape, 4096 uniformly random parameter values per
// parameterization region, in random order.
//
// Kernels: "table" is GeneratedKernel (the pair chosen at run time, the patch
// kernels called through the generated patch table's function pointers);
// "inline" is GeneratedPairKernel (the pair a template argument, the kernels
// inlined). TinySolver gets the inline kernels and, for its residual-only
// evaluations, the generated pair_F.
//
// Same accuracy: TinySolver stops on cost = |F|^2 / 2 < cost_threshold; that
// is set to tol^2 / 2 with tol the evaluator's own absolute tolerance, and its
// other stopping rules (cost change 1e-6, gradient 1e-10, step 1e-8 by
// default, all of which stop it long before |F| < 1e-14) are switched off, so
// both stop on |F| < tol or at the iteration bound. Before timing, every
// point is solved by all of them and the agreement is printed.
//
// This is the only translation unit that includes Ceres (Eigen compiles
// slowly).

#include <benchmark/benchmark.h>
#include <ceres/tiny_solver.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "cross_cylinders.hpp"
#include "scenes.hpp"
#include "shapes/curve_cache.hpp"
#include "shapes/curve_eval.hpp"
#include "two_spheres.hpp"

namespace {

using namespace shapes::curve;
using shapes::test::HandScene;
namespace sg = shapes_gen::two_spheres;
namespace cg = shapes_gen::cross;

constexpr int kPerRegion = 4096;

// ---- the two scenes, their kernels and a run-time pair -> static kernel switch

struct Spheres {
    static constexpr const char* name = "spheres";
    static constexpr bool single_pair = true;
    using Table = GeneratedKernel<sg::pairs, sg::patches, sg::pair_FJ>;
    template <int K> using Inline = GeneratedPairKernel<sg::pairs, sg::patches, sg::pair_FJ, K>;
    static HandScene scene() { return shapes::test::spheres::scene(); }
    template <class Fn> static void with_pair(uint32_t, Fn&& fn) { fn(Inline<0>{}); }
    template <int K> static void F_static(const double u[4], double f[3]) { sg::pair_F(K, u, f); }
};

struct Cylinders {
    static constexpr const char* name = "cylinders";
    static constexpr bool single_pair = false;
    using Table = GeneratedKernel<cg::pairs, cg::patches, cg::pair_FJ>;
    template <int K> using Inline = GeneratedPairKernel<cg::pairs, cg::patches, cg::pair_FJ, K>;
    static HandScene scene() { return shapes::test::cylinders::scene(); }
    template <class Fn> static void with_pair(uint32_t pair, Fn&& fn) {
        switch (pair) {
        case 0:
            fn(Inline<0>{});
            break;
        case 1:
            fn(Inline<1>{});
            break;
        case 2:
            fn(Inline<2>{});
            break;
        default:
            fn(Inline<3>{});
            break;
        }
    }
    template <int K> static void F_static(const double u[4], double f[3]) { cg::pair_F(K, u, f); }
};

template <class Kernel> struct PairOf;
template <auto& Pairs, auto& Patches, auto FJ, int K>
struct PairOf<GeneratedPairKernel<Pairs, Patches, FJ, K>> {
    static constexpr int value = K;
};

// The parameter values of every region, and where each one starts.
struct Workload {
    HandScene sc;
    std::vector<uint32_t> curve_of_region;
    std::vector<std::vector<double>> c;      // per region
    std::vector<std::vector<uint32_t>> conv; // convergence region of each value
    size_t points = 0;
};

template <class Scene> const Workload& workload() {
    static const Workload w = [] {
        Workload w;
        w.sc = Scene::scene();
        const CurveSet& cs = w.sc.cs;
        std::mt19937_64 rng(2026);
        w.curve_of_region.resize(cs.regions.size());
        for (uint32_t cv = 0; cv < cs.curves.size(); ++cv)
            for (uint32_t r = 0; r < cs.curves[cv].region_count; ++r)
                w.curve_of_region[cs.curves[cv].first_region + r] = cv;
        for (const ParamRegion& pr : cs.regions) {
            std::uniform_real_distribution<double> d(pr.lo, pr.hi);
            std::vector<double> c(kPerRegion);
            std::vector<uint32_t> k(kPerRegion);
            for (int i = 0; i < kPerRegion; ++i) {
                c[i] = d(rng);
                k[i] = find_convergence_region(cs, pr, c[i]);
            }
            w.c.push_back(std::move(c));
            w.conv.push_back(std::move(k));
            w.points += kPerRegion;
        }
        return w;
    }();
    return w;
}

// ---- TinySolver on the same system

template <class Scene, class Kernel> struct TinyProblem {
    using Scalar = double;
    enum { NUM_RESIDUALS = 3, NUM_PARAMETERS = 3 };
    int var = 0;
    std::array<uint8_t, 3> dep{};
    double c = 0;

    bool operator()(const double* x, double* residuals, double* jacobian) const {
        constexpr int K = PairOf<Kernel>::value;
        double u[4];
        u[var] = c;
        for (int j = 0; j < 3; ++j) u[dep[j]] = x[j];
        if (!jacobian) {
            Scene::template F_static<K>(u, residuals);
            return true;
        }
        double J[3][4];
        Kernel::fj(K, u, residuals, J);
        for (int j = 0; j < 3; ++j) // column-major 3x3
            for (int i = 0; i < 3; ++i) jacobian[3 * j + i] = J[i][dep[j]];
        return true;
    }
};

template <class Problem> struct Tiny {
    ceres::TinySolver<Problem> solver;
    explicit Tiny(double tol, int max_iterations) {
        solver.options.cost_threshold = tol * tol / 2;
        solver.options.function_tolerance = 0;
        solver.options.gradient_tolerance = 0;
        solver.options.parameter_tolerance = 0;
        solver.options.max_num_iterations = max_iterations;
    }
};

// Runs TinySolver on every value of region r; out[i] gets u, residual and
// the iteration count (its iterations: accepted and rejected LM steps).
template <class Scene> struct TinyRun {
    uint64_t iterations = 0;
    size_t converged = 0;
};

template <class Scene>
TinyRun<Scene> tiny_region(const Workload& w, uint32_t r, std::vector<CurvePoint>* out) {
    const CurveSet& cs = w.sc.cs;
    const ParamRegion& pr = cs.regions[r];
    const double tol = absolute_tolerance(cs, {});
    TinyRun<Scene> run;
    Scene::with_pair(cs.curves[w.curve_of_region[r]].pair, [&](auto kernel) {
        using Problem = TinyProblem<Scene, decltype(kernel)>;
        Tiny<Problem> tiny(tol, 50);
        Problem problem;
        problem.var = pr.var;
        problem.dep = pr.dependent();
        const auto& cv = w.c[r];
        for (size_t i = 0; i < cv.size(); ++i) {
            problem.c = cv[i];
            const auto& s = cs.conv[w.conv[r][i]].start;
            Eigen::Vector3d x(s[0], s[1], s[2]);
            const auto& sum = tiny.solver.Solve(problem, &x);
            run.iterations += uint64_t(sum.iterations);
            const bool ok = sum.status == decltype(tiny.solver)::COST_TOO_SMALL;
            run.converged += ok;
            if (out) {
                CurvePoint p;
                p.u[pr.var] = cv[i];
                for (int j = 0; j < 3; ++j) p.u[problem.dep[j]] = x[j];
                p.residual = std::sqrt(2 * sum.final_cost);
                p.iterations = uint32_t(sum.iterations);
                p.status = ok ? Status::Converged : Status::NotConverged;
                out->push_back(p);
            }
        }
    });
    return run;
}

// ---- the evaluator, scalar and batch, with either kernel

struct BatchBuffers {
    std::vector<double> u[4], p[3], res;
    std::vector<uint8_t> it;
    std::vector<Status> status;
    CurvePointArrays out;
    explicit BatchBuffers(size_t n) : res(n), it(n), status(n) {
        for (int j = 0; j < 4; ++j) out.u[j] = (u[j].resize(n), u[j].data());
        for (int j = 0; j < 3; ++j) out.p[j] = (p[j].resize(n), p[j].data());
        out.residual = res.data();
        out.iterations = it.data();
        out.status = status.data();
    }
};

// One point at a time, every output stored as the batch stores it (so that
// the compiler cannot drop work the batch has to do).
template <class Scene, bool Inline>
void scalar_region(const Workload& w, uint32_t r, BatchBuffers& buf) {
    const CurveSet& cs = w.sc.cs;
    const uint32_t cv = w.curve_of_region[r];
    auto body = [&](const auto& kernel) {
        const auto& c = w.c[r];
        for (size_t i = 0; i < c.size(); ++i) {
            const CurvePoint p = evaluate(cs, cv, r, c[i], kernel);
            for (int j = 0; j < 4; ++j) buf.u[j][i] = p.u[j];
            for (int j = 0; j < 3; ++j) buf.p[j][i] = p.p[j];
            buf.res[i] = p.residual;
            buf.it[i] = uint8_t(p.iterations);
            buf.status[i] = p.status;
        }
    };
    if constexpr (Inline)
        Scene::with_pair(cs.curves[cv].pair, body);
    else
        body(typename Scene::Table{});
}

template <class Scene, bool Inline>
BatchSummary batch_region(const Workload& w, uint32_t r, BatchBuffers& buf,
                          BatchIsa isa = BatchIsa::Auto) {
    const CurveSet& cs = w.sc.cs;
    const uint32_t cv = w.curve_of_region[r];
    BatchSummary s;
    NewtonOptions opt;
    opt.isa = isa;
    auto body = [&](const auto& kernel) {
        s = evaluate_batch(cs, cv, r, w.c[r], buf.out, kernel, opt);
    };
    if constexpr (Inline)
        Scene::with_pair(cs.curves[cv].pair, body);
    else
        body(typename Scene::Table{});
    return s;
}

// ---- agreement check before timing

// Distance in units in the last place (huge across signs or for NaN).
uint64_t ulps(double a, double b) {
    if (a == b) return 0;
    if (std::isnan(a) || std::isnan(b) || std::signbit(a) != std::signbit(b)) return ~0ull;
    const int64_t ia = std::bit_cast<int64_t>(a), ib = std::bit_cast<int64_t>(b);
    return uint64_t(ia > ib ? ia - ib : ib - ia);
}

// The instruction sets the batch can run on here, and their names.
std::vector<BatchIsa> isas() {
    std::vector<BatchIsa> v{BatchIsa::Baseline};
    for (BatchIsa i : {BatchIsa::Avx2, BatchIsa::Avx512})
        if (batch_isa(i) == i) v.push_back(i);
    return v;
}

const char* isa_name(BatchIsa i) {
    switch (i) {
    case BatchIsa::Avx2:
        return "avx2";
    case BatchIsa::Avx512:
        return "avx512";
    default:
        return "baseline";
    }
}

template <class Scene> void check() {
    const Workload& w = workload<Scene>();
    const CurveSet& cs = w.sc.cs;
    const std::vector<BatchIsa> sets = isas();
    size_t ours_ok = 0, tiny_ok = 0;
    std::vector<size_t> batch_ok(sets.size()), batch_same(sets.size());
    std::vector<uint64_t> max_ulps(sets.size());
    uint64_t ours_it = 0, tiny_it = 0;
    double max_res = 0, tiny_max_res = 0, max_du = 0;
    for (uint32_t r = 0; r < cs.regions.size(); ++r) {
        std::vector<CurvePoint> tiny;
        const TinyRun<Scene> t = tiny_region<Scene>(w, r, &tiny);
        tiny_ok += t.converged;
        tiny_it += t.iterations;
        std::vector<CurvePoint> ours;
        Scene::with_pair(cs.curves[w.curve_of_region[r]].pair, [&](auto kernel) {
            for (size_t i = 0; i < w.c[r].size(); ++i) {
                const CurvePoint p = evaluate(cs, w.curve_of_region[r], r, w.c[r][i], kernel);
                ours_ok += p.status == Status::Converged;
                ours_it += p.iterations;
                max_res = std::max(max_res, p.residual);
                if (tiny[i].status == Status::Converged)
                    tiny_max_res = std::max(tiny_max_res, tiny[i].residual);
                for (int j = 0; j < 4; ++j)
                    max_du = std::max(max_du, std::fabs(p.u[j] - tiny[i].u[j]));
                ours.push_back(p);
            }
        });
        for (size_t k = 0; k < sets.size(); ++k) {
            BatchBuffers buf(w.c[r].size());
            const BatchSummary bs = batch_region<Scene, true>(w, r, buf, sets[k]);
            if (bs.isa != sets[k])
                std::printf("  batch ran on %s, not %s\n", isa_name(bs.isa), isa_name(sets[k]));
            batch_ok[k] += bs.converged;
            for (size_t i = 0; i < ours.size(); ++i) {
                bool same = buf.status[i] == ours[i].status;
                for (int j = 0; j < 4; ++j) {
                    same &= buf.u[j][i] == ours[i].u[j];
                    max_ulps[k] = std::max(max_ulps[k], ulps(buf.u[j][i], ours[i].u[j]));
                }
                batch_same[k] += same;
            }
        }
    }
    const double n = double(w.points);
    std::printf("%s, %zu points, stop at |F| <= %.1e:\n"
                "  evaluator   %zu converged, %.2f Newton steps/point, max |F| %.1e\n",
                Scene::name, w.points, absolute_tolerance(cs, {}), ours_ok, double(ours_it) / n,
                max_res);
    for (size_t k = 0; k < sets.size(); ++k)
        std::printf(
            "  batch %-8s %zu converged, %zu identical to scalar, max %llu ulp apart in u\n",
            isa_name(sets[k]), batch_ok[k], batch_same[k], (unsigned long long)max_ulps[k]);
    std::printf("  TinySolver  %zu converged, %.2f LM iterations/point, max |F| %.1e, "
                "max |u - u_evaluator| %.1e\n",
                tiny_ok, double(tiny_it) / n, tiny_max_res, max_du);
}

// ---- the benchmarks

template <class Scene, bool Inline> void BM_scalar(benchmark::State& state) {
    const Workload& w = workload<Scene>();
    BatchBuffers buf(kPerRegion);
    for (auto _ : state) {
        for (uint32_t r = 0; r < w.c.size(); ++r) {
            scalar_region<Scene, Inline>(w, r, buf);
            benchmark::DoNotOptimize(buf.u[0].data());
        }
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(w.points));
}

template <class Scene, bool Inline> void BM_batch(benchmark::State& state) {
    const Workload& w = workload<Scene>();
    const BatchIsa isa = BatchIsa(state.range(0));
    BatchBuffers buf(kPerRegion);
    uint64_t it = 0;
    size_t ok = 0;
    for (auto _ : state) {
        for (uint32_t r = 0; r < w.c.size(); ++r) {
            const BatchSummary s = batch_region<Scene, Inline>(w, r, buf, isa);
            it += s.iterations;
            ok += s.converged;
            benchmark::DoNotOptimize(buf.u[0].data());
        }
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(w.points));
    state.counters["steps/pt"] = double(it) / double(ok ? ok : 1);
}

template <class Scene> void BM_tiny(benchmark::State& state) {
    const Workload& w = workload<Scene>();
    size_t ok = 0;
    for (auto _ : state)
        for (uint32_t r = 0; r < w.c.size(); ++r) ok += tiny_region<Scene>(w, r, nullptr).converged;
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(w.points));
    state.counters["converged"] =
        double(ok) / double(state.iterations() ? state.iterations() * w.points : 1);
}

// The curve point cache of one object becoming active (paper section 5):
// fill at `density` points per unit of parameter, then release. The
// multi-pair scene can only use the run-time pair kernel (one kernel serves
// every curve of the object); the single-pair one is timed with both.
template <class Scene, bool Inline> void BM_cache_fill(benchmark::State& state) {
    const Workload& w = workload<Scene>();
    const double density = double(state.range(0));
    CurvePointCache cache;
    CacheFillReport rep;
    for (auto _ : state) {
        if constexpr (Inline)
            Scene::with_pair(0, [&](auto kernel) { rep = cache.fill(w.sc.cs, kernel, density); });
        else
            rep = cache.fill(w.sc.cs, typename Scene::Table{}, density);
        cache.release();
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(rep.points));
    state.counters["points"] = double(rep.points);
    state.counters["bytes"] = double(rep.bytes);
    state.counters["failed"] = double(rep.not_converged + rep.out_of_range);
}

// Console output plus a record of each benchmark's points per second.
// Console output plus a record of each benchmark's points per second: the
// median of the repetitions if there are several (--benchmark_repetitions),
// else the one run.
class Recorder : public benchmark::ConsoleReporter {
  public:
    std::map<std::string, double> rate, median;
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& run : runs) {
            const auto it = run.counters.find("items_per_second");
            if (it == run.counters.end()) continue;
            const std::string& name = run.run_name.function_name;
            if (run.run_type == Run::RT_Iteration) rate[name] = it->second.value;
            if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median")
                median[name] = it->second.value;
        }
        ConsoleReporter::ReportRuns(runs);
    }
    double get(const std::string& name) const {
        if (const auto m = median.find(name); m != median.end()) return m->second;
        const auto r = rate.find(name);
        return r == rate.end() ? 0.0 : r->second;
    }
};

template <class Scene> void register_scene() {
    const std::string s = Scene::name;
    benchmark::RegisterBenchmark(("scalar_table/" + s).c_str(), BM_scalar<Scene, false>);
    benchmark::RegisterBenchmark(("scalar_inline/" + s).c_str(), BM_scalar<Scene, true>);
    // The batch on the best instruction set there is (what evaluate_batch
    // does by default), and on each one below it.
    const std::vector<BatchIsa> sets = isas();
    benchmark::RegisterBenchmark(("batch_table/" + s).c_str(), BM_batch<Scene, false>)
        ->Arg(int(BatchIsa::Auto));
    benchmark::RegisterBenchmark(("batch_inline/" + s).c_str(), BM_batch<Scene, true>)
        ->Arg(int(BatchIsa::Auto));
    for (size_t k = 0; k + 1 < sets.size(); ++k)
        benchmark::RegisterBenchmark(
            ("batch_inline_" + std::string(isa_name(sets[k])) + "/" + s).c_str(),
            BM_batch<Scene, true>)
            ->Arg(int(sets[k]));
    benchmark::RegisterBenchmark(("tinysolver/" + s).c_str(), BM_tiny<Scene>);
    benchmark::RegisterBenchmark(("cache_fill_table/" + s).c_str(), BM_cache_fill<Scene, false>)
        ->Arg(64);
    if (Scene::single_pair)
        benchmark::RegisterBenchmark(("cache_fill_inline/" + s).c_str(), BM_cache_fill<Scene, true>)
            ->Arg(64);
}

} // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    check<Spheres>();
    check<Cylinders>();
    register_scene<Spheres>();
    register_scene<Cylinders>();
    Recorder rec;
    benchmark::RunSpecifiedBenchmarks(&rec);
    std::printf("\ncurve points per second, one core (Mpts/s), and the ratio to TinySolver; "
                "batch on %s:\n",
                isa_name(batch_isa(BatchIsa::Auto)));
    for (const char* s : {"spheres", "cylinders"}) {
        const auto get = [&](const std::string& what) { return rec.get(what + "/" + s); };
        const double tiny = get("tinysolver");
        std::printf("%-9s", s);
        for (const char* what : {"scalar_table", "scalar_inline", "batch_table", "batch_inline"}) {
            const double v = get(what);
            std::printf("  %s %6.2f (%5.1fx)", what, v / 1e6, tiny > 0 ? v / tiny : 0.0);
        }
        std::printf("  tinysolver %6.2f\n", tiny / 1e6);
        const std::vector<BatchIsa> sets = isas();
        if (sets.size() > 1) {
            std::printf("%-9s", "");
            for (size_t k = 0; k + 1 < sets.size(); ++k) {
                const double v = get(std::string("batch_inline_") + isa_name(sets[k]));
                std::printf("  batch_inline on %s %6.2f (%5.1fx)", isa_name(sets[k]), v / 1e6,
                            tiny > 0 ? v / tiny : 0.0);
            }
            std::printf("\n");
        }
    }
    benchmark::Shutdown();
    return 0;
}
