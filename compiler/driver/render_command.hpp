// `shapesc render` (lang-spec/render.md): a model drawn headless by the
// instancing player (runtime/player) into a PNG. The model is compiled to
// its GLSL vertex and fragment shaders in-process; every patch of the
// chosen objects becomes its static domain triangles (runtime/tess), cut
// into sampling triangles no longer than --edge in parameter units, each
// drawn as one instance of the NNN mesh with --n segments per edge.
//
// An object with CSG needs its patches trimmed by the baked intersection
// curves, which the player cannot do yet: such an object is refused with a
// message, unless --untrimmed asks for its patches uncut (a debugging view,
// labelled as such: it is not the object's surface).
#pragma once

#include "driver.hpp"
#include "shapes/player.hpp"

#include <string>

namespace shapes::driver {

struct RenderRequest {
    Request model;      // input, -I, -D
    std::string output; // -o OUT.png
    int width = 800, height = 600;
    std::string view;   // AZIMUTH,ELEVATION[,DISTANCE] in degrees (empty: the default)
    double edge = 0.25; // parametric edge length of the sampling triangles
    int n = 4;          // instance mesh segments per edge
    bool wireframe = false;
    std::string object; // --object NAME (empty: every object)
    bool untrimmed = false;
    std::string shobj;        // --shobj PATH: the CSG object's bake (empty: bake it now)
    int timed_frames = 0;     // --time N: draw N more frames and report ms per frame
    bool check_edges = false; // --check-edges: the crack checker on the drawn triangles
};

// Exit status: 0 written, 1 error (message on stderr), 2 bad options.
int render(const RenderRequest& request);

// What render draws, without drawing it (the player bench uses it too): the
// shaders, the sampling triangles, the bounds. The same exit statuses, 0
// when `scene` is ready.
struct DrawSummary {
    size_t patches = 0;
    uint64_t static_triangles = 0;
    player::View view;
    double radius = 1; // the bounding sphere's
    // The distance between the surface and the drawn triangles (at the edge
    // midpoints and centroids of the instance mesh's triangles, on up to
    // 2048 sampled sampling triangles), in model units.
    double max_error = 0, mean_error = 0;
    uint64_t error_samples = 0;
    bool csg = false; // some object drawn has a CSG operation
    // CSG objects drawn trimmed (csg_draw.hpp): their patches by state, the
    // spans, the curve points evaluated for this density and the CPU time.
    size_t trimmed_objects = 0, csg_patches = 0, whole = 0, trimmed = 0, dropped = 0, spans = 0;
    uint64_t curve_points = 0;
    double curve_seconds = 0, subdivide_seconds = 0;
};
int prepare_draw(const RenderRequest& request, player::DrawScene& scene, DrawSummary& summary);

// `shapesc view`: the same scene in a window (player::run_window), its
// density changed by keys; --frames N and --screenshot PATH for scripted
// runs (tests under xvfb-run). Exit status as render's.
struct ViewRequest {
    RenderRequest render; // the model, the objects, the first density, the view
    int frames = 0;
    std::string screenshot;
};
int view(const ViewRequest& request);

} // namespace shapes::driver
