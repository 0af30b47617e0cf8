// shapesc: the command line. `compile` writes one target; `build` writes every
// target of a model into a folder and prints what it produced (the README's
// main job); `stats` prints the size figures the benchmark tabulates; `bake`
// certifies the intersection curves into a .shobj and `info` describes one
// (bake_command.hpp); `render` draws a model headless into a PNG
// (render_command.hpp).
#include "bake_command.hpp"
#include "driver.hpp"
#include "render_command.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace {

using shapes::driver::Request;
using shapes::driver::Result;
using shapes::driver::Target;

std::string default_stdlib(const char* argv0) {
    if (const char* env = std::getenv("SHAPES_STDLIB")) return env;
    std::error_code ec;
    auto exe = std::filesystem::canonical("/proc/self/exe", ec);
    if (!ec) {
        auto installed = exe.parent_path().parent_path() / "share" / "shapes" / "stdlib";
        if (std::filesystem::exists(installed / "std.shape")) return installed.string();
    }
    (void)argv0;
    return SHAPES_STDLIB_DIR;
}

bool write_file(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    return static_cast<bool>(out);
}

bool write_result(const Result& r, Target t, const std::string& path) {
    const std::string data =
        t == Target::Spirv ? std::string(r.binary.begin(), r.binary.end()) : r.text;
    if (path.empty() || path == "-") {
        std::cout << data;
        return static_cast<bool>(std::cout);
    }
    return write_file(path, data);
}

int count_lines(const std::string& s) {
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "shapesc: compiles Shapes models to GLSL, HLSL, SPIR-V, C++ point and C++ interval "
        "code"};
    app.set_version_flag("--version", std::string("shapesc ") + SHAPES_VERSION);
    app.require_subcommand(1);

    Request rq;
    std::string target = "glsl", stage = "vert", spirv_from = "glsl", output, dump;
    std::vector<std::string> defines;
    auto add_common = [&](CLI::App* sub) {
        sub->add_option("file", rq.input, "the model, a .shape file")->required();
        sub->add_option("-I", rq.front.include_dirs, "add a folder to the import search path");
        sub->add_option("-D", defines, "override a param: -D name=value");
        sub->add_option("--module", rq.module,
                        "C++ namespace of generated code (default: file stem)");
    };

    CLI::App* compile = app.add_subcommand("compile", "compile a model to one target");
    add_common(compile);
    compile->add_option("--target", target, "glsl|hlsl|spirv|cpp|cpp-interval|ir")
        ->check(CLI::IsMember({"glsl", "hlsl", "spirv", "cpp", "cpp-interval", "ir"}));
    compile->add_option("--stage", stage, "shader stage: vert|frag")
        ->check(CLI::IsMember({"vert", "frag"}));
    compile->add_option("--spirv-from", spirv_from, "SPIR-V source language: glsl|hlsl")
        ->check(CLI::IsMember({"glsl", "hlsl"}));
    compile->add_flag("--no-spirv-opt{false}", rq.spirv_optimize, "skip SPIR-V size optimisation");
    compile->add_option("-o", output, "output file (default: standard output)");
    compile->add_option("--dump", dump,
                        "print the program after a pass: tokens|ast|lower|deriv (comma-separated)");

    std::string out_dir = "out";
    CLI::App* build = app.add_subcommand("build", "compile a model to every target and summarise");
    add_common(build);
    build->add_option("-o", out_dir, "output folder (default: out)");

    CLI::App* stats = app.add_subcommand("stats", "print size figures of a model as one line");
    add_common(stats);

    shapes::driver::BakeRequest bake_rq;
    CLI::App* bake = app.add_subcommand(
        "bake", "certify a model's CSG intersection curves into a runtime object (.shobj)");
    add_common(bake);
    bake->add_option("-o", bake_rq.output, "the object to write, OUT.shobj")->required();
    bake->add_option("--json", bake_rq.json, "also write a JSON report");
    bake->add_option("--object", bake_rq.object,
                     "bake only this object (default: every object with CSG)");
    bake->add_option("--keep-build", bake_rq.keep_build,
                     "build the bake program in this folder and keep it (default: a temporary "
                     "folder, removed)");
    bake->add_flag("--quiet", bake_rq.quiet, "no progress line on stderr");
    bake->add_option("--units", bake_rq.units,
                     "compile the bake program as N translation units at once (default: one "
                     "per hardware thread, fewer for small models)")
        ->check(CLI::Range(1, 16));
    bake->add_option("--max-depth", bake_rq.max_depth,
                     "splits of a 4D box before it is unresolved (default 100)")
        ->check(CLI::PositiveNumber);
    bake->add_option("--max-boxes", bake_rq.max_boxes,
                     "boxes one pair may visit per attempt (default 1000000)")
        ->check(CLI::PositiveNumber);
    bake->add_option("--max-conv-depth", bake_rq.max_conv_depth,
                     "halvings when covering a region with convergence regions (default 30)")
        ->check(CLI::PositiveNumber);
    bake->add_option("--max-proof-depth", bake_rq.max_proof_depth,
                     "pieces (2^N) one start point's proof may use: fewer stored regions, more "
                     "bake time (default 16)")
        ->check(CLI::PositiveNumber);
    bake->add_option("--conv-refine", bake_rq.conv_refine,
                     "bisection steps that lengthen each convergence region: fewer stored "
                     "regions, more bake time (default 2)")
        ->check(CLI::Range(0, 16));
    bake->add_flag("--wide-starts", bake_rq.wide_starts,
                   "keep start points in double precision: 28 more bytes per convergence "
                   "region, about 0.2 fewer Newton iterations per curve point");
    bake->add_flag("--fixed-starts", bake_rq.fixed_starts,
                   "no start slopes: every convergence region starts Newton at one point; "
                   "no 16-byte slope entries, more bake time and more regions where the curve "
                   "moves far across one");
    bake->add_option("--time-limit", bake_rq.time_limit,
                     "seconds each stage of one pair may take (default 20)")
        ->check(CLI::PositiveNumber);
    bake->add_option("--verify", bake_rq.verify,
                     "after the bake, check the certification on N sampled parameter values "
                     "(Newton as at run time, then a proven enclosure); a refutation is exit 1");

    shapes::driver::RenderRequest render_rq;
    CLI::App* render = app.add_subcommand(
        "render", "draw a model headless (OSMesa) with the instancing player into a PNG");
    add_common(render);
    render->add_option("-o", render_rq.output, "the image to write, OUT.png")->required();
    render->add_option("--width", render_rq.width, "image width in pixels (default 800)")
        ->check(CLI::Range(1, 16384));
    render->add_option("--height", render_rq.height, "image height in pixels (default 600)")
        ->check(CLI::Range(1, 16384));
    render->add_option("--view", render_rq.view,
                       "AZIMUTH,ELEVATION[,DISTANCE]: the camera's direction from the scene's "
                       "centre in degrees (Z up), and its distance (default 35,25 and framing "
                       "the whole scene)");
    render->add_option("--edge", render_rq.edge,
                       "longest parametric edge of a sampling triangle (default 0.25)");
    render->add_option("--n", render_rq.n,
                       "segments per edge of the instance mesh: n^2 triangles per sampling "
                       "triangle (default 4)");
    render->add_flag("--wireframe", render_rq.wireframe, "draw the triangles' edges only");
    render->add_option("--object", render_rq.object, "draw only this object (default: all)");
    render->add_flag("--untrimmed", render_rq.untrimmed,
                     "draw CSG objects' patches uncut (a debugging view: not the CSG result)");
    render->add_option("--shobj", render_rq.shobj,
                       "the CSG object's .shobj from `shapesc bake` (default: bake it now)");
    render->add_flag("--check-edges", render_rq.check_edges,
                     "report the drawn triangles' open edges (the crack checker, on the vertex "
                     "shader's output through transform feedback)");
    render
        ->add_option("--time", render_rq.timed_frames,
                     "draw N more frames and report milliseconds per frame")
        ->check(CLI::Range(0, 100000));

    shapes::driver::ViewRequest view_rq;
    CLI::App* view =
        app.add_subcommand("view", "show a model in a window (GLFW): drag to orbit, scroll to "
                                   "zoom, ] [ edge, n m mesh N, w wireframe, Esc to close");
    add_common(view);
    view->add_option("--width", view_rq.render.width, "window width (default 800)")
        ->check(CLI::Range(1, 16384));
    view->add_option("--height", view_rq.render.height, "window height (default 600)")
        ->check(CLI::Range(1, 16384));
    view->add_option("--view", view_rq.render.view, "AZIMUTH,ELEVATION[,DISTANCE] to start from");
    view->add_option("--edge", view_rq.render.edge, "the first sampling edge (default 0.25)");
    view->add_option("--n", view_rq.render.n, "the first instance mesh N (default 4)");
    view->add_flag("--wireframe", view_rq.render.wireframe, "start in wireframe");
    view->add_option("--object", view_rq.render.object, "show only this object");
    view->add_flag("--untrimmed", view_rq.render.untrimmed,
                   "show CSG objects' patches uncut (a debugging view)");
    view->add_option("--shobj", view_rq.render.shobj,
                     "the CSG object's .shobj from `shapesc bake` (default: bake it now)");
    view->add_option("--frames", view_rq.frames, "close after N frames (scripted runs)")
        ->check(CLI::Range(0, 1000000));
    view->add_option("--screenshot", view_rq.screenshot,
                     "with --frames: write the last frame to this PNG");

    std::string info_file;
    CLI::App* info =
        app.add_subcommand("info", "describe a runtime object (.shobj): footprint and regions");
    info->add_option("file", info_file, "the object, a .shobj file")->required();

    CLI11_PARSE(app, argc, argv);
    if (*info) return shapes::driver::info(info_file);

    rq.front.stdlib_dir = default_stdlib(argv[0]);
    for (const std::string& d : defines) {
        auto eq = d.find('=');
        if (eq == std::string::npos || eq == 0) {
            std::cerr << "shapesc: -D expects name=value, got '" << d << "'\n";
            return 2;
        }
        rq.front.defines.emplace_back(d.substr(0, eq), d.substr(eq + 1));
    }
    if (!dump.empty()) {
        std::stringstream ss(dump);
        for (std::string p; std::getline(ss, p, ',');) {
            const auto& known = shapes::driver::dump_passes();
            if (std::find(known.begin(), known.end(), p) == known.end()) {
                std::cerr << "shapesc: unknown --dump pass '" << p
                          << "' (tokens, ast, lower, deriv)\n";
                return 2;
            }
            rq.dumps.push_back(p);
        }
    }
    rq.stage = stage == "frag" ? shapes::back::Stage::Fragment : shapes::back::Stage::Vertex;
    rq.spirv_from = spirv_from == "hlsl" ? shapes::driver::SpirvSource::Hlsl
                                         : shapes::driver::SpirvSource::Glsl;

    if (*bake) {
        bake_rq.model = rq;
        return shapes::driver::bake(bake_rq);
    }
    if (*render) {
        render_rq.model = rq;
        return shapes::driver::render(render_rq);
    }
    if (*view) {
        view_rq.render.model = rq;
        view_rq.render.output.clear();
        if (!view_rq.screenshot.empty() && view_rq.frames == 0) {
            std::cerr << "shapesc: view: --screenshot needs --frames N\n";
            return 2;
        }
        return shapes::driver::view(view_rq);
    }
    if (*compile) {
        rq.target = *shapes::driver::parse_target(target);
        Result r = shapes::driver::compile(rq);
        std::cout << r.dump_text;
        if (!r.ok) {
            std::cerr << r.diagnostics;
            return 1;
        }
        if (!write_result(r, rq.target, output)) {
            std::cerr << "shapesc: cannot write '" << output << "'\n";
            return 1;
        }
        return 0;
    }

    struct Job {
        Target t;
        shapes::back::Stage s;
        shapes::driver::SpirvSource from;
        const char* label;
    };
    using shapes::back::Stage;
    using shapes::driver::SpirvSource;
    const Job jobs[] = {
        {Target::Glsl, Stage::Vertex, SpirvSource::Glsl, "GLSL vertex"},
        {Target::Glsl, Stage::Fragment, SpirvSource::Glsl, "GLSL fragment"},
        {Target::Hlsl, Stage::Vertex, SpirvSource::Glsl, "HLSL vertex"},
        {Target::Hlsl, Stage::Fragment, SpirvSource::Glsl, "HLSL pixel"},
        {Target::Spirv, Stage::Vertex, SpirvSource::Glsl, "SPIR-V vertex (from GLSL)"},
        {Target::Spirv, Stage::Vertex, SpirvSource::Hlsl, "SPIR-V vertex (from HLSL)"},
        {Target::Spirv, Stage::Fragment, SpirvSource::Glsl, "SPIR-V fragment"},
        {Target::Cpp, Stage::Vertex, SpirvSource::Glsl, "C++ point code"},
        {Target::CppInterval, Stage::Vertex, SpirvSource::Glsl, "C++ interval code"},
        {Target::Ir, Stage::Vertex, SpirvSource::Glsl, "IR and derivatives"},
    };
    const std::string stem = std::filesystem::path(rq.input).stem().string();
    if (*build) std::filesystem::create_directories(out_dir);
    std::string stats_line;
    Result first;
    bool have_first = false;
    for (const Job& j : jobs) {
        Request one = rq;
        one.target = j.t;
        one.stage = j.s;
        one.spirv_from = j.from;
        auto t0 = std::chrono::steady_clock::now();
        Result r = shapes::driver::compile(one);
        double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                        .count();
        if (!r.ok) {
            std::cerr << r.diagnostics;
            return 1;
        }
        if (!have_first) {
            first = r;
            have_first = true;
            if (*build)
                std::printf("%s: %zu patch(es), %zu CSG pair(s); nodes: f %zu, f+d1 %zu, "
                            "f+d1+d2 %zu (unshared d1 %.0f, d2 %.0f)\n",
                            rq.input.c_str(), r.patches, r.pairs, r.counts.f, r.counts.first,
                            r.counts.second, r.counts.tree_first, r.counts.tree_second);
        }
        std::string ext = shapes::driver::target_extension(j.t, j.s);
        if (j.t == Target::Spirv && j.from == SpirvSource::Hlsl) ext = ".hlsl.vert.spv";
        if (*build) {
            const std::string path = (std::filesystem::path(out_dir) / (stem + ext)).string();
            if (!write_result(r, j.t, path)) {
                std::cerr << "shapesc: cannot write '" << path << "'\n";
                return 1;
            }
            if (j.t == Target::Spirv)
                std::printf("  %-28s %-32s %6zu bytes (%zu before size optimisation)  %6.1f ms\n",
                            j.label, path.c_str(), r.spirv.after, r.spirv.before, ms);
            else
                std::printf("  %-28s %-32s %6d lines (%d kernel statements)  %6.1f ms\n", j.label,
                            path.c_str(), count_lines(r.text), r.kernel_lines, ms);
        } else {
            char buf[160];
            if (j.t == Target::Spirv)
                std::snprintf(
                    buf, sizeof buf, " %s_spirv_bytes=%zu %s_spirv_bytes_unopt=%zu",
                    j.from == SpirvSource::Hlsl ? "hlsl" : (j.s == Stage::Vertex ? "glsl" : "frag"),
                    r.spirv.after,
                    j.from == SpirvSource::Hlsl ? "hlsl" : (j.s == Stage::Vertex ? "glsl" : "frag"),
                    r.spirv.before);
            else
                std::snprintf(buf, sizeof buf, " %s_%s_lines=%d", shapes::driver::target_name(j.t),
                              j.s == Stage::Vertex ? "vert" : "frag", count_lines(r.text));
            stats_line += buf;
        }
    }
    if (*stats) {
        std::printf(
            "model=%s patches=%zu pairs=%zu nodes_f=%zu nodes_d1=%zu nodes_d2=%zu tree_d1=%.0f "
            "tree_d2=%.0f%s\n",
            stem.c_str(), first.patches, first.pairs, first.counts.f, first.counts.first,
            first.counts.second, first.counts.tree_first, first.counts.tree_second,
            stats_line.c_str());
    }
    return 0;
}
