// player_bench: triangles per second through the instancing player on
// OSMesa/llvmpipe, against the same triangles drawn from a prebuilt static
// vertex buffer in the same context and run, frames alternating; the ratio
// is the cost of generating the surface in the vertex shader over drawing a
// stored mesh (the paper's claim is that it is small). The static buffer is
// the instanced draw's own vertex shader output, captured by transform
// feedback, so both draw the same triangles with the same fragment shader;
// the capture also feeds the crack checker (open edges, tess::check_edges).
//
// Models without CSG are drawn as they are; CSG samples only with
// --untrimmed (their patches uncut, not the CSG result: a load test of the
// same shaders and triangle counts), until the player trims.
#include "driver/render_command.hpp"
#include "shapes/player.hpp"
#include "shapes/tess.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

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
                        "[--n N] [--untrimmed] [--knob] [MODEL.shape ...]\n(default: "
                        "samples/sphere.shape; with --untrimmed also the CSG samples; --knob: "
                        "every edge in 1, 0.5, 0.25, 0.125 times n in 1, 2, 4, 8 instead of "
                        "--edge and --n)\n");
            return 0;
        } else
            models.push_back(a);
    }
    if (models.empty()) {
        const std::string dir = std::string(SHAPES_SOURCE_DIR) + "/samples/";
        models.push_back(dir + "sphere.shape");
        if (untrimmed)
            for (const char* s : {"speaker", "wheel0", "wheel1", "wheel2", "tire"})
                models.push_back(dir + s + ".shape");
    }
    std::printf("player_bench: %d frames of each kind at %dx%d, edge %g, NNN n=%d%s\n", frames,
                width, height, edge, n, untrimmed ? ", CSG samples untrimmed" : "");
    std::printf("%-10s %5s %3s %7s %9s %9s %9s %9s %6s %9s %9s %6s %6s %9s %9s\n", "model", "edge",
                "n", "patches", "instances", "triangles", "inst ms", "static ms", "ratio",
                "inst Mt/s", "stat Mt/s", "open", "degen", "max err", "mean err");
    std::vector<std::pair<double, int>> settings{{edge, n}};
    if (knob) {
        settings.clear();
        for (double e : {1.0, 0.5, 0.25, 0.125})
            for (int k : {1, 2, 4, 8}) settings.push_back({e, k});
    }
    int status = 0;
    std::string renderer;
    for (const std::string& model : models)
        for (const auto& [set_edge, set_n] : settings) {
            shapes::driver::RenderRequest rq;
            rq.model.input = model;
            rq.model.front.stdlib_dir = SHAPES_STDLIB_DIR;
            rq.edge = set_edge;
            rq.n = set_n;
            rq.untrimmed = untrimmed;
            shapes::player::DrawScene scene;
            shapes::driver::DrawSummary summary;
            if (shapes::driver::prepare_draw(rq, scene, summary) != 0) {
                status = 1;
                continue;
            }
            shapes::player::Options o;
            o.width = width;
            o.height = height;
            o.view = summary.view;
            shapes::player::Measurement m;
            shapes::player::Stats st;
            std::string error;
            if (!shapes::player::measure_offscreen(scene, o, frames, true, m, st, error)) {
                std::fprintf(stderr, "player_bench: %s: %s\n", model.c_str(), error.c_str());
                status = 1;
                continue;
            }
            renderer = st.renderer + ", " + st.version;
            // Footprint against an indexed mesh of the same triangles (so of
            // the same error), at the paper's 22 bytes a triangle (section 6):
            // the model's is its code, the paper's 6 bytes per statement of
            // the HLSL vertex shader, and no data without CSG. CSG models need
            // their baked data and their trimmed triangle counts: not yet.
            std::string footprint = "-";
            if (!summary.csg) {
                shapes::driver::Request hlsl = rq.model;
                hlsl.target = shapes::driver::Target::Hlsl;
                const shapes::driver::Result h = shapes::driver::compile(hlsl);
                const double model_bytes = 6.0 * h.kernel_lines;
                const double mesh_bytes = 22.0 * double(m.triangles);
                char buf[96];
                std::snprintf(buf, sizeof buf, "%.0f B / %.0f B = %.0fx", model_bytes, mesh_bytes,
                              model_bytes > 0 ? mesh_bytes / model_bytes : 0.0);
                footprint = buf;
            }
            const shapes::tess::EdgeReport e = shapes::tess::check_edges(m.captured, 6);
            std::string name = model.substr(model.find_last_of('/') + 1);
            name = name.substr(0, name.find('.'));
            std::printf("%-10s %5g %3d %7zu %9llu %9llu %9.2f %9.2f %6.2f %9.2f %9.2f %6llu %6llu "
                        "%9.3g %9.3g\n",
                        name.c_str(), set_edge, set_n, summary.patches,
                        (unsigned long long)st.instances, (unsigned long long)m.triangles,
                        m.instanced_ms, m.static_ms, m.instanced_ms / m.static_ms,
                        m.triangles / (m.instanced_ms * 1e3), m.triangles / (m.static_ms * 1e3),
                        (unsigned long long)e.open, (unsigned long long)e.degenerate,
                        summary.max_error, summary.mean_error);
            std::printf("           footprint, model / mesh of these triangles: %s\n",
                        footprint.c_str());
        }
    std::printf("renderer: %s\n", renderer.c_str());
    std::printf("ratio = instanced ms / static ms per frame (1: the generated surface costs "
                "nothing over a stored mesh); open: edges of the captured triangles that no "
                "other triangle shares (0 on a watertight closed surface); degen: edges of "
                "collapsed triangles (poles); max err, mean err: the distance between the "
                "surface and the drawn triangles at the mesh triangles' edge midpoints and "
                "centroids, in model units\n");
    return status;
}
