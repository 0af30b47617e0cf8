// player_bench: triangles per second through the instancing player on
// OSMesa/llvmpipe, against the same triangles drawn from a prebuilt static
// vertex buffer in the same context and run, frames alternating; the ratio
// is the cost of generating the surface in the vertex shader over drawing a
// stored mesh (the paper's claim is that it is small). The static buffer is
// the instanced draw's own vertex shader output, captured by transform
// feedback, so both draw the same triangles with the same fragment shader;
// the capture also feeds the crack checker (open edges, tess::check_edges),
// whose open edges are attributed to the batch of their one triangle (the
// capture is batch by batch: plain instances, trimmed NNN, trimmed NN1).
//
// CSG samples are baked once here (shapesc bake, into a temporary folder)
// and drawn trimmed from that .shobj; --untrimmed draws their patches uncut
// instead (not the CSG result: a load test of the same shaders). Per model
// it also reports the CPU time of a frame at this density (the curve points
// by Newton, the subdivision, the upload of the instance streams, the draw)
// and the footprint against an indexed mesh of the drawn triangles at the
// paper's 22 bytes a triangle. At the end every table again as Markdown.
#include "driver/bake_command.hpp"
#include "driver/render_command.hpp"
#include "shapes/player.hpp"
#include "shapes/shobj.hpp"
#include "shapes/tess.hpp"

#include <array>
#include <bit>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <unordered_map>
#include <vector>

namespace {

namespace fs = std::filesystem;

// The triangles (index in the captured soup, 6 floats a vertex) of the
// open edges, one per open edge, with the same key as tess::check_edges
// (the exact bits of the endpoints, -0 as 0).
std::vector<uint64_t> open_edge_triangles(const std::vector<float>& soup) {
    using Key = std::array<uint32_t, 3>;
    auto key = [&](size_t v) {
        Key k;
        for (int c = 0; c < 3; ++c) {
            const float x = soup[v * 6 + size_t(c)];
            k[size_t(c)] = std::bit_cast<uint32_t>(x == 0.0f ? 0.0f : x);
        }
        return k;
    };
    struct Hash {
        size_t operator()(const std::array<Key, 2>& e) const {
            uint64_t h = 1469598103934665603ull;
            for (const Key& k : e)
                for (uint32_t x : k) h = (h ^ x) * 1099511628211ull;
            return size_t(h);
        }
    };
    struct Use {
        uint32_t count = 0;
        uint64_t triangle = 0;
    };
    std::unordered_map<std::array<Key, 2>, Use, Hash> edges;
    const uint64_t triangles = soup.size() / 18;
    edges.reserve(size_t(triangles) * 2);
    for (uint64_t t = 0; t < triangles; ++t)
        for (int e = 0; e < 3; ++e) {
            Key a = key(3 * t + size_t(e)), b = key(3 * t + size_t((e + 1) % 3));
            if (a == b) continue;
            if (b < a) std::swap(a, b);
            Use& u = edges[{a, b}];
            ++u.count;
            u.triangle = t;
        }
    std::vector<uint64_t> open;
    for (const auto& [e, u] : edges)
        if (u.count == 1) open.push_back(u.triangle);
    return open;
}

struct Row {
    std::string name;
    double edge = 0;
    int n = 0;
    shapes::driver::DrawSummary summary;
    uint64_t plain = 0, nnn = 0, nn1 = 0; // instances
    shapes::player::Measurement m;
    shapes::tess::EdgeReport edges;
    std::array<uint64_t, 3> open{0, 0, 0}; // by batch
    uint64_t open_at_curve = 0;            // of the NNN batch's: on instances with a curve corner
    bool trimmed = false;                  // a CSG object drawn trimmed
    // Footprint: -1 where it is not measured (a CSG model drawn untrimmed).
    double data_bytes = -1, code_bytes = -1;
    double trim_bytes = 0; // of data_bytes: the trimmed domains' sections
};

std::string thousands(uint64_t x) {
    std::string s = std::to_string(x);
    for (int i = int(s.size()) - 3; i > 0; i -= 3) s.insert(size_t(i), " ");
    return s;
}

} // namespace

int main(int argc, char** argv) {
    int frames = 20, width = 800, height = 600, n = 4;
    double edge = 0.25;
    bool untrimmed = false;
    bool knob = false;
    std::vector<std::string> models;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "player_bench: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--frames")
            frames = std::atoi(value());
        else if (a == "--width")
            width = std::atoi(value());
        else if (a == "--height")
            height = std::atoi(value());
        else if (a == "--n")
            n = std::atoi(value());
        else if (a == "--edge")
            edge = std::atof(value());
        else if (a == "--untrimmed")
            untrimmed = true;
        else if (a == "--knob")
            knob = true;
        else if (a == "--help") {
            std::printf("usage: player_bench [--frames F] [--width W] [--height H] [--edge L] "
                        "[--n N] [--untrimmed] [--knob] [MODEL.shape ...]\n(default: every "
                        "sample in samples/, CSG ones baked and drawn trimmed; --untrimmed: "
                        "CSG objects' patches uncut; --knob: every edge in 1, 0.5, 0.25, 0.125 "
                        "times n in 1, 2, 4, 8 instead of --edge and --n)\n");
            return 0;
        } else
            models.push_back(a);
    }
    if (frames < 1) {
        std::fprintf(stderr, "player_bench: --frames must be at least 1\n");
        return 2;
    }
    if (models.empty()) {
        const std::string dir = std::string(SHAPES_SOURCE_DIR) + "/samples/";
        for (const char* s : {"sphere", "bottle", "speaker", "wheel0", "wheel1", "wheel2", "tire",
                              "flange", "gear"})
            models.push_back(dir + s + ".shape");
    }
    std::string tmpl = (fs::temp_directory_path() / "player-bench-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) {
        std::fprintf(stderr, "player_bench: cannot create a temporary folder for the bakes\n");
        return 1;
    }
    const fs::path work = tmpl;
    std::printf("player_bench: %d frames of each kind at %dx%d, edge %g, NNN n=%d%s\n", frames,
                width, height, edge, n,
                untrimmed ? ", CSG objects untrimmed" : ", CSG objects trimmed");
    std::vector<std::pair<double, int>> settings{{edge, n}};
    if (knob) {
        settings.clear();
        for (double e : {1.0, 0.5, 0.25, 0.125})
            for (int k : {1, 2, 4, 8}) settings.push_back({e, k});
    }
    int status = 0;
    std::string renderer;
    std::vector<Row> rows;
    for (const std::string& model : models) {
        std::string name = model.substr(model.find_last_of('/') + 1);
        name = name.substr(0, name.find('.'));
        shapes::driver::Request base;
        base.input = model;
        base.front.stdlib_dir = SHAPES_STDLIB_DIR;
        // The code estimate as the bake makes it (bake_command.cpp): 6 bytes
        // a statement of the HLSL vertex shader and, with CSG, of the C++
        // point code the Newton evaluator runs.
        shapes::driver::Request hlsl = base, cpp = base;
        hlsl.target = shapes::driver::Target::Hlsl;
        cpp.target = shapes::driver::Target::Cpp;
        const shapes::driver::Result h = shapes::driver::compile(hlsl);
        const shapes::driver::Result c = shapes::driver::compile(cpp);
        if (!h.ok || !c.ok) {
            std::fprintf(stderr, "player_bench: %s does not compile:\n%s", model.c_str(),
                         (h.ok ? c : h).diagnostics.c_str());
            status = 1;
            continue;
        }
        const bool csg = c.pairs > 0;
        // A CSG model: baked once, its .shobj given to every draw.
        std::string shobj;
        double data_bytes = csg ? -1 : 0, trim_bytes = 0, code_bytes = 6.0 * h.kernel_lines;
        if (csg && !untrimmed) {
            shapes::driver::BakeRequest br;
            br.model = base;
            br.output = (work / (name + ".shobj")).string();
            br.quiet = true;
            std::printf("baking %s:\n", name.c_str());
            std::fflush(stdout);
            const int baked = shapes::driver::bake(br);
            const auto loaded = shapes::shobj::read_file(br.output);
            if (baked != 0 || !loaded) {
                std::fprintf(stderr, "player_bench: %s: the bake failed (exit %d%s%s)\n",
                             name.c_str(), baked, loaded ? "" : "; ",
                             loaded ? "" : loaded.error().to_string().c_str());
                status = 1;
                continue;
            }
            shobj = br.output;
            const shapes::shobj::Footprint f = shapes::shobj::footprint(loaded->sections);
            data_bytes = double(f.data);
            // The trimmed domains' five sections (format 2.2), the rest
            // being the curves the paper's Table 1 counts.
            trim_bytes = 0;
            for (const auto& sec : f.sections)
                if (sec.name.starts_with("trim ") || sec.name == "curve vertices" ||
                    sec.name == "curve spans")
                    trim_bytes += double(sec.bytes);
            code_bytes = 6.0 * (h.kernel_lines + c.newton_lines);
        }
        for (const auto& [set_edge, set_n] : settings) {
            shapes::driver::RenderRequest rq;
            rq.model = base;
            rq.edge = set_edge;
            rq.n = set_n;
            rq.untrimmed = untrimmed;
            rq.shobj = shobj;
            shapes::player::DrawScene scene;
            Row row;
            row.name = name;
            row.edge = set_edge;
            row.n = set_n;
            if (shapes::driver::prepare_draw(rq, scene, row.summary) != 0) {
                status = 1;
                continue;
            }
            row.trimmed = row.summary.trimmed_objects > 0;
            row.plain = scene.instances.size();
            row.nnn = scene.trimmed_nnn.size();
            row.nn1 = scene.trimmed_nn1.size();
            shapes::player::Options o;
            o.width = width;
            o.height = height;
            o.view = row.summary.view;
            shapes::player::Stats st;
            std::string error;
            if (!shapes::player::measure_offscreen(scene, o, frames, true, row.m, st, error)) {
                std::fprintf(stderr, "player_bench: %s: %s\n", model.c_str(), error.c_str());
                status = 1;
                continue;
            }
            renderer = st.renderer + ", " + st.version;
            row.edges = shapes::tess::check_edges(row.m.captured, 6);
            const uint64_t per_nnn = uint64_t(set_n) * uint64_t(set_n),
                           per_nn1 = 2 * uint64_t(set_n) - 1;
            const uint64_t end0 = row.plain * per_nnn, end1 = end0 + row.nnn * per_nnn;
            if (end1 + row.nn1 * per_nn1 != row.m.triangles)
                std::fprintf(stderr, "player_bench: %s: the batches' triangles do not add up\n",
                             name.c_str());
            // The capture is batch by batch: plain, trimmed NNN, trimmed NN1.
            for (const uint64_t t : open_edge_triangles(row.m.captured))
                if (t < end0)
                    ++row.open[0];
                else if (t < end1) {
                    ++row.open[1];
                    row.open_at_curve += scene.trimmed_nnn[size_t((t - end0) / per_nnn)].mask != 0;
                } else
                    ++row.open[2];
            row.m.captured.clear();
            row.m.captured.shrink_to_fit();
            if (!untrimmed || !csg) {
                row.data_bytes = data_bytes;
                row.trim_bytes = trim_bytes;
                row.code_bytes = code_bytes;
            }
            const Row& r = row;
            const shapes::driver::DrawSummary& s = r.summary;
            std::printf("%s: edge %g, n %d: %zu patches", r.name.c_str(), r.edge, r.n, s.patches);
            if (r.trimmed)
                std::printf(" (CSG: %zu whole, %zu trimmed, %zu dropped)", s.whole, s.trimmed,
                            s.dropped);
            std::printf("; instances %llu plain, %llu NNN, %llu NN1; %llu triangles\n",
                        (unsigned long long)r.plain, (unsigned long long)r.nnn,
                        (unsigned long long)r.nn1, (unsigned long long)r.m.triangles);
            std::printf("  instanced %.2f ms, static %.2f ms, ratio %.2f; %.2f and %.2f M "
                        "triangles/s\n",
                        r.m.instanced_ms, r.m.static_ms, r.m.instanced_ms / r.m.static_ms,
                        r.m.triangles / (r.m.instanced_ms * 1e3),
                        r.m.triangles / (r.m.static_ms * 1e3));
            std::printf("  error max %.3g, mean %.3g; edges %llu, open %llu (plain %llu, NNN "
                        "%llu of which %llu on instances with a curve corner, NN1 %llu), on more "
                        "than two triangles %llu, collapsed %llu\n",
                        s.max_error, s.mean_error, (unsigned long long)r.edges.edges,
                        (unsigned long long)r.edges.open, (unsigned long long)r.open[0],
                        (unsigned long long)r.open[1], (unsigned long long)r.open_at_curve,
                        (unsigned long long)r.open[2], (unsigned long long)r.edges.overshared,
                        (unsigned long long)r.edges.degenerate);
            std::printf("  CPU per frame: curve %.2f ms (%llu points), subdivision %.2f ms, "
                        "upload %.2f ms (%.2f MB), draw %.2f ms\n",
                        1e3 * s.curve_seconds, (unsigned long long)s.curve_points,
                        1e3 * s.subdivide_seconds, r.m.upload_ms, r.m.upload_bytes / 1e6,
                        r.m.instanced_ms);
            if (r.code_bytes >= 0 && r.data_bytes >= 0)
                std::printf("  footprint: model %.0f B (data %.0f, of which trim %.0f, + code "
                            "%.0f), mesh of these triangles %.0f B, mesh / model %.0f\n",
                            r.data_bytes + r.code_bytes, r.data_bytes, r.trim_bytes, r.code_bytes,
                            22.0 * r.m.triangles,
                            22.0 * r.m.triangles / (r.data_bytes + r.code_bytes));
            std::fflush(stdout);
            rows.push_back(std::move(row));
        }
    }
    std::error_code ec;
    fs::remove_all(work, ec);

    std::printf("\nrenderer: %s\n\n", renderer.c_str());
    std::printf("| model | edge | n | patches (whole/trimmed/dropped) | instances (plain/NNN/NN1) "
                "| triangles | instanced ms | static ms | ratio | instanced M tri/s | static M "
                "tri/s | max error | open edges (plain/NNN/NN1) |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Row& r : rows) {
        const shapes::driver::DrawSummary& s = r.summary;
        char patches[64];
        if (r.trimmed)
            std::snprintf(patches, sizeof patches, "%zu (%zu/%zu/%zu)", s.patches, s.whole,
                          s.trimmed, s.dropped);
        else
            std::snprintf(patches, sizeof patches, "%zu", s.patches);
        std::printf("| %s | %g | %d | %s | %s / %s / %s | %s | %.1f | %.1f | %.2f | %.2f | %.2f "
                    "| %.2g | %s (%s/%s/%s) |\n",
                    r.name.c_str(), r.edge, r.n, patches, thousands(r.plain).c_str(),
                    thousands(r.nnn).c_str(), thousands(r.nn1).c_str(),
                    thousands(r.m.triangles).c_str(), r.m.instanced_ms, r.m.static_ms,
                    r.m.instanced_ms / r.m.static_ms, r.m.triangles / (r.m.instanced_ms * 1e3),
                    r.m.triangles / (r.m.static_ms * 1e3), s.max_error,
                    thousands(r.edges.open).c_str(), thousands(r.open[0]).c_str(),
                    thousands(r.open[1]).c_str(), thousands(r.open[2]).c_str());
    }
    std::printf("\n| model | edge | n | curve points | curve ms | subdivision ms | upload ms "
                "(MB) | draw ms | CPU ms | draw share |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Row& r : rows) {
        const shapes::driver::DrawSummary& s = r.summary;
        const double cpu =
            1e3 * (s.curve_seconds + s.subdivide_seconds) + r.m.upload_ms + r.m.instanced_ms;
        std::printf("| %s | %g | %d | %s | %.2f | %.2f | %.2f (%.2f) | %.1f | %.1f | %.0f%% |\n",
                    r.name.c_str(), r.edge, r.n, thousands(s.curve_points).c_str(),
                    1e3 * s.curve_seconds, 1e3 * s.subdivide_seconds, r.m.upload_ms,
                    r.m.upload_bytes / 1e6, r.m.instanced_ms, cpu,
                    cpu > 0 ? 100.0 * r.m.instanced_ms / cpu : 0.0);
    }
    std::printf("\n| model | edge | n | max error | triangles | data B | of which trim B | code B "
                "| model B | mesh B (upper bound) | mesh / model |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Row& r : rows) {
        if (r.code_bytes < 0 || r.data_bytes < 0) continue;
        const double model_bytes = r.data_bytes + r.code_bytes, mesh = 22.0 * r.m.triangles;
        std::printf(
            "| %s | %g | %d | %.2g | %s | %s | %s | %s | %s | %s | %.0f |\n", r.name.c_str(),
            r.edge, r.n, r.summary.max_error, thousands(r.m.triangles).c_str(),
            thousands(uint64_t(r.data_bytes)).c_str(), thousands(uint64_t(r.trim_bytes)).c_str(),
            thousands(uint64_t(r.code_bytes)).c_str(), thousands(uint64_t(model_bytes)).c_str(),
            thousands(uint64_t(mesh)).c_str(), model_bytes > 0 ? mesh / model_bytes : 0.0);
    }
    std::printf(
        "\nratio = instanced ms / static ms per frame (1: the generated surface costs nothing "
        "over a stored mesh); open: edges of the captured triangles that no other triangle "
        "shares, by the batch of that triangle (0 on a watertight closed surface); max error: "
        "the distance between the surface and the drawn triangles at the NNN mesh triangles' "
        "edge midpoints and centroids (plain and trimmed NNN instances; the NN1 strips along "
        "the curves are not sampled), in model units. CPU per frame: curve = the Newton points "
        "for this density, subdivision = the sampling triangles, upload = the instance streams "
        "into fresh buffers (glBufferData + glFinish), draw = the instanced frame (llvmpipe "
        "runs the vertex shader on the CPU). Footprint: model = the .shobj's data (trim: "
        "its trimmed domains' sections) + 6 bytes a statement (HLSL vertex shader, and with CSG "
        "the C++ point code); mesh = 22 bytes a "
        "drawn triangle (paper section 6): an upper bound, the player's mesh is uniform in the "
        "parameters, a mesh adapted to curvature needs fewer triangles for the same error\n");
    return status;
}
