// Compile-time benchmark over the samples: for each sample and target, the
// time to compile from source, with the sizes of what was produced as
// counters (GLSL/HLSL lines, SPIR-V bytes before and after size optimisation,
// C++ lines, kernel statements, derivative node counts shared and unshared).
// The baseline beside each sample's full compile is the front end alone
// (target `ir`), so the table shows what the backends cost on top of it.
//
//   ./build/bench/compile_bench --benchmark_counters_tabular=true
#include "driver/driver.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>

namespace fs = std::filesystem;
using shapes::driver::Request;
using shapes::driver::Result;
using shapes::driver::SpirvSource;
using shapes::driver::Target;

namespace {

int lines(const std::string& s) {
    return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

void compile_one(benchmark::State& state, std::string path, Target target, SpirvSource from) {
    Request rq;
    rq.input = path;
    rq.target = target;
    rq.spirv_from = from;
    rq.front.stdlib_dir = std::string(SHAPES_SOURCE_DIR) + "/stdlib";
    Result r;
    for (auto _ : state) {
        r = shapes::driver::compile(rq);
        if (!r.ok) {
            state.SkipWithError(r.diagnostics.c_str());
            return;
        }
        benchmark::DoNotOptimize(r.text.data());
    }
    state.counters["patches"] = static_cast<double>(r.patches);
    state.counters["pairs"] = static_cast<double>(r.pairs);
    state.counters["nodes_f"] = static_cast<double>(r.counts.f);
    state.counters["nodes_d1"] = static_cast<double>(r.counts.first);
    state.counters["nodes_d2"] = static_cast<double>(r.counts.second);
    state.counters["tree_d1"] = r.counts.tree_first;
    state.counters["tree_d2"] = r.counts.tree_second;
    if (target == Target::Spirv) {
        state.counters["spv_bytes"] = static_cast<double>(r.spirv.before);
        state.counters["spv_opt_bytes"] = static_cast<double>(r.spirv.after);
    } else {
        state.counters["lines"] = lines(r.text);
        state.counters["kernel_stmts"] = r.kernel_lines;
    }
}

int register_samples() {
    std::vector<fs::path> samples;
    for (const auto& e : fs::directory_iterator(fs::path(SHAPES_SOURCE_DIR) / "samples"))
        if (e.path().extension() == ".shape") samples.push_back(e.path());
    std::sort(samples.begin(), samples.end());
    struct T {
        const char* name;
        Target t;
        SpirvSource from;
    };
    const T targets[] = {{"ir(front end only)", Target::Ir, SpirvSource::Glsl},
                         {"glsl", Target::Glsl, SpirvSource::Glsl},
                         {"hlsl", Target::Hlsl, SpirvSource::Glsl},
                         {"spirv(glsl)", Target::Spirv, SpirvSource::Glsl},
                         {"spirv(hlsl)", Target::Spirv, SpirvSource::Hlsl},
                         {"cpp", Target::Cpp, SpirvSource::Glsl},
                         {"cpp-interval", Target::CppInterval, SpirvSource::Glsl}};
    for (const fs::path& s : samples)
        for (const T& t : targets)
            benchmark::RegisterBenchmark((s.stem().string() + "/" + t.name).c_str(), compile_one,
                                         s.string(), t.t, t.from)
                ->Unit(benchmark::kMillisecond);
    return 0;
}

const int registered = register_samples();

} // namespace

BENCHMARK_MAIN();
