// The OpenGL instancing player (paper section 5): every domain sampling
// triangle is one instance of an instance mesh (shapes/tess.hpp), drawn in
// one instanced draw per instance-mesh type per object; the vertex shader is
// the compiler's GLSL (`shapesc compile --target glsl`), which evaluates the
// surface at b0 p0 + b1 p1 + b2 p2. Core profile 3.3 or later (the
// generated shaders ask for 4.50).
//
// render_offscreen draws into an OSMesa buffer (no display, no GPU: Mesa's
// llvmpipe); the same Renderer draws into any current context whose entry
// points a loader provides.
#pragma once

#include "shapes/tess.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace shapes::player {

struct View {
    double azimuth_deg = 35, elevation_deg = 25; // camera direction from the target, Z up
    double distance = 0;                         // from the target; 0: frame the whole scene
};

// What to draw: the shaders, the instances, and the scene's bounding sphere
// (for framing and the depth range).
struct DrawScene {
    std::string vertex_glsl, fragment_glsl;
    std::vector<tess::SamplingTriangle> instances;
    // CSG objects' sampling triangles (shapes/tess.hpp, subdivide_trimmed):
    // corners on a curve carry their 3D point, drawn with the NNN mesh and,
    // where an edge is a curve edge, the NN1 mesh. Each non-empty list is one
    // more instanced draw; a scene without CSG has neither.
    std::vector<tess::ExplicitTriangle> trimmed_nnn, trimmed_nn1;
    // The curve points those instances were built from, and the seconds
    // the Newton evaluator took for them (the window's title shows the rate).
    uint64_t curve_points = 0;
    double curve_seconds = 0;
    int n = 4; // the instance meshes' segments per edge
    std::array<double, 3> center{0, 0, 0};
    double radius = 1;
    std::array<float, 4> color{0.75f, 0.72f, 0.66f, 1.0f};
};

struct Frame {
    int width = 0, height = 0;
    std::vector<uint8_t> rgba; // top row first
};

struct Stats {
    uint64_t instances = 0, triangles = 0; // per frame
    double ms_per_frame = 0;               // draw + finish, mean over the frames timed
    int frames_timed = 0;
    std::string renderer, version; // GL_RENDERER, GL_VERSION
};

struct Options {
    int width = 800, height = 600;
    View view;
    bool wireframe = false;
    int timed_frames = 0; // extra frames drawn only to time them
};

// Renders one frame headless through OSMesa. False with a message naming
// the cause (no context, a shader that does not compile, with its log).
bool render_offscreen(const DrawScene& scene, const Options& options, Frame& out, Stats& stats,
                      std::string& error);

// The instanced draw against the same triangles from a prebuilt static
// vertex buffer (captured from the instanced draw's vertex shader by
// transform feedback), in one context, frames alternating between the two.
struct Measurement {
    int frames = 0;                         // of each kind
    uint64_t triangles = 0;                 // per frame, both kinds
    double instanced_ms = 0, static_ms = 0; // per frame, mean (draw + glFinish)
    double capture_ms = 0;                  // the transform feedback pass once
    // The instance streams (plain, trimmed NNN, trimmed NN1) uploaded again
    // into fresh buffers once per frame and discarded, as the paper's player
    // does after each object: per frame, mean (glBufferData + glFinish), and
    // the bytes uploaded per frame. Not part of instanced_ms.
    double upload_ms = 0;
    uint64_t upload_bytes = 0;
    // The captured vertices (world position, world normal: 6 floats each,
    // 3 a triangle) when asked for.
    std::vector<float> captured;
};
bool measure_offscreen(const DrawScene& scene, const Options& options, int frames,
                       bool keep_capture, Measurement& out, Stats& stats, std::string& error);

// A window through GLFW (OpenGL 4.5 core; under Xvfb too): drag to orbit,
// scroll to zoom, ] and [ halve and double the sampling triangles' edge,
// n and m raise and lower the instance mesh's N, w toggles the wireframe,
// Escape closes. The title shows the triangles, milliseconds per frame, curve
// points per second and the estimated geometric error. `frames` > 0 closes
// the window after that many frames (tests); `screenshot` then writes the
// last frame.
struct Density {
    double edge = 0.25;
    int n = 4;
};
struct WindowOptions {
    int width = 960, height = 720;
    View view;
    Density density;
    bool wireframe = false;
    int frames = 0;
    std::string screenshot;
    std::string title;
};
// Builds the scene for a density: the instances, and the error estimate
// (model units) the title shows. False with a message.
using Rebuild = std::function<bool(const Density&, DrawScene&, double& error, std::string& why)>;
bool run_window(const WindowOptions& options, const Rebuild& rebuild, Stats& stats,
                std::string& error);

// Writes an 8-bit RGBA PNG (libpng).
bool write_png(const std::string& path, const Frame& frame, std::string& error);
// Reads an 8-bit RGBA PNG, any PNG libpng reads converted to RGBA.
bool read_png(const std::string& path, Frame& frame, std::string& error);

} // namespace shapes::player
