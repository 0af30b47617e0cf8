// `shapesc render`: images against reviewed goldens (tests/render/golden,
// rewritten by `cmake --build build --target update-render-goldens`), the
// triangle counts against shapes/tess.hpp's formula, and the refusals.
//
// Tolerance: llvmpipe renders the same bits run after run on one machine;
// across Mesa versions and CPUs rasterisation and shading differ slightly.
// A golden holds when at most 0.5% of the pixels differ by more than 24 in
// any channel and the mean difference over all channels is at most 1.5.
#include "shapes/player.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct Outcome {
    int status = -1;
    std::string out, err;
};

Outcome shapesc(const std::string& args, const std::string& tag) {
    const std::string out = std::string(SHAPES_RENDER_OUT) + "/" + tag + ".stdout";
    const std::string err = std::string(SHAPES_RENDER_OUT) + "/" + tag + ".stderr";
    const std::string cmd = std::string(SHAPESC_PATH) + " " + args + " >" + out + " 2>" + err;
    Outcome r;
    const int s = std::system(cmd.c_str());
    r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
    auto slurp = [](const std::string& p) {
        std::ifstream in(p);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    };
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

std::string sample(const std::string& name) {
    return std::string(SHAPES_SOURCE_DIR) + "/samples/" + name;
}
std::string out_path(const std::string& name) {
    return std::string(SHAPES_RENDER_OUT) + "/" + name;
}

shapes::player::Frame load(const std::string& path) {
    shapes::player::Frame f;
    std::string error;
    EXPECT_TRUE(shapes::player::read_png(path, f, error)) << error;
    return f;
}

struct Difference {
    double mean = 0; // over all channels
    double over = 0; // share of pixels with a channel off by more than 24
};
Difference compare(const shapes::player::Frame& a, const shapes::player::Frame& b) {
    Difference d;
    if (a.width != b.width || a.height != b.height) return {255, 1};
    const size_t n = size_t(a.width) * size_t(a.height);
    size_t over = 0;
    double sum = 0;
    for (size_t p = 0; p < n; ++p) {
        int worst = 0;
        for (int c = 0; c < 4; ++c) {
            const int x = std::abs(int(a.rgba[4 * p + c]) - int(b.rgba[4 * p + c]));
            sum += x;
            worst = std::max(worst, x);
        }
        over += worst > 24;
    }
    d.mean = sum / (4.0 * double(n));
    d.over = double(over) / double(n);
    return d;
}

// Pixels that are not the background (the clear colour 0.93, 0.93, 0.95).
double covered(const shapes::player::Frame& f) {
    size_t n = 0;
    for (size_t p = 0; p < f.rgba.size() / 4; ++p) {
        const int r = f.rgba[4 * p], g = f.rgba[4 * p + 1], b = f.rgba[4 * p + 2];
        n += std::abs(r - 237) + std::abs(g - 237) + std::abs(b - 242) > 12;
    }
    return double(n) / double(f.rgba.size() / 4);
}

void golden(const std::string& name, const std::string& args) {
    const std::string png = out_path(name + ".png");
    const Outcome r = shapesc("render " + args + " -o " + png, name);
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string gold =
        std::string(SHAPES_SOURCE_DIR) + "/tests/render/golden/" + name + ".png";
    if (std::getenv("SHAPES_UPDATE_GOLDENS")) {
        std::filesystem::create_directories(std::filesystem::path(gold).parent_path());
        std::filesystem::copy_file(png, gold, std::filesystem::copy_options::overwrite_existing);
        std::printf("rewrote %s\n", gold.c_str());
        return;
    }
    ASSERT_TRUE(std::filesystem::exists(gold))
        << gold << " is missing: cmake --build build --target update-render-goldens";
    const Difference d = compare(load(png), load(gold));
    EXPECT_LE(d.over, 0.005) << name << ": " << d.over * 100 << "% of the pixels off by > 24";
    EXPECT_LE(d.mean, 1.5) << name << ": mean difference " << d.mean;
}

} // namespace

TEST(RenderGolden, Sphere) {
    golden("sphere", sample("sphere.shape") + " --width 320 --height 240");
}

TEST(RenderGolden, Torus) {
    golden("torus",
           std::string(SHAPES_SOURCE_DIR) + "/tests/in/torus.shape --width 320 --height 240");
}

// Every CSG sample, baked, trimmed and drawn (the paper's Table 1 samples
// and ours), and the drilled sphere of the bake tests.
TEST(RenderGolden, Speaker) {
    golden("speaker", sample("speaker.shape") + " --width 320 --height 240");
}
TEST(RenderGolden, Wheel0) {
    golden("wheel0", sample("wheel0.shape") + " --width 320 --height 240");
}
TEST(RenderGolden, Wheel1) {
    golden("wheel1", sample("wheel1.shape") + " --width 320 --height 240");
}
TEST(RenderGolden, Wheel2) {
    golden("wheel2", sample("wheel2.shape") + " --width 320 --height 240");
}
TEST(RenderGolden, Tire) {
    golden("tire", sample("tire.shape") + " --width 320 --height 240 --view 20,15");
}
TEST(RenderGolden, Flange) {
    golden("flange", sample("flange.shape") + " --width 320 --height 240");
}
TEST(RenderGolden, Gear) {
    golden("gear", sample("gear.shape") + " --width 320 --height 240");
}
TEST(RenderGolden, Bottle) {
    golden("bottle", sample("bottle.shape") + " --width 320 --height 240");
}
TEST(RenderGolden, DrilledSphere) {
    golden("drilled_sphere", std::string(SHAPES_SOURCE_DIR) +
                                 "/tests/bake/sphere_cylinder.shape --width 320 --height 240 "
                                 "--view 30,50");
}

TEST(RenderGolden, SphereWireframe) {
    golden("sphere_wireframe",
           sample("sphere.shape") + " --width 320 --height 240 --wireframe --edge 0.5 --n 2");
}

// The comparison itself: a different view of the sphere is not within the
// tolerance of the golden (so a golden cannot pass whatever is drawn).
TEST(Render, AnotherViewIsNotTheGolden) {
    const std::string png = out_path("sphere_other.png");
    const Outcome r = shapesc("render " + sample("sphere.shape") +
                                  " --width 320 --height 240 --view 35,25,2.5 -o " + png,
                              "sphere_other");
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string gold = std::string(SHAPES_SOURCE_DIR) + "/tests/render/golden/sphere.png";
    ASSERT_TRUE(std::filesystem::exists(gold));
    const Difference d = compare(load(png), load(gold));
    EXPECT_TRUE(d.over > 0.005 || d.mean > 1.5) << d.over << " " << d.mean;
}

TEST(Render, DrawsTheSurfaceFilledAndAsWireframe) {
    const Outcome a = shapesc("render " + sample("sphere.shape") + " --width 200 --height 200 -o " +
                                  out_path("fill.png"),
                              "fill");
    const Outcome b = shapesc("render " + sample("sphere.shape") +
                                  " --width 200 --height 200 --wireframe --edge 1 --n 1 -o " +
                                  out_path("wire.png"),
                              "wire");
    ASSERT_EQ(a.status, 0) << a.err;
    ASSERT_EQ(b.status, 0) << b.err;
    const auto fa = load(out_path("fill.png")), fb = load(out_path("wire.png"));
    // The sphere fills about pi r^2 of the frame; its wireframe, coarse, much less.
    EXPECT_GT(covered(fa), 0.15);
    EXPECT_GT(covered(fb), 0.02);
    EXPECT_LT(covered(fb), 0.9 * covered(fa));
}

// sphere(1): theta in [0, pi], a in [0, 2 pi]; two static triangles cut k
// times, k = ceil(diagonal / edge), and n^2 triangles per sampling triangle.
TEST(Render, TriangleCountsFollowTheFormula) {
    for (const auto& [edge, n] : {std::pair{0.5, 3}, std::pair{0.1, 1}, std::pair{2.0, 8}}) {
        char args[128];
        std::snprintf(args, sizeof args, " --width 64 --height 64 --edge %g --n %d -o ", edge, n);
        const Outcome r =
            shapesc("render " + sample("sphere.shape") + args + out_path("count.png"), "count");
        ASSERT_EQ(r.status, 0) << r.err;
        const double pi = 3.14159265358979323846;
        const long k = long(std::ceil(std::hypot(pi, 2 * pi) / edge));
        const long sampling = 2 * k * k, triangles = sampling * n * n;
        EXPECT_NE(r.out.find(std::to_string(sampling) + " sampling triangles"), std::string::npos)
            << r.out;
        EXPECT_NE(r.out.find(": " + std::to_string(triangles) + " triangles"), std::string::npos)
            << r.out;
    }
}

// The crack checker on the vertex shader's own output (transform feedback):
// the torus, periodic in both parameters, is closed bit for bit across both
// seams; the sphere is closed but for the ring at theta = pi, where
// sin(float(pi)) = -8.7e-8 leaves a hole of that radius (k n edges), while
// the pole at theta = 0 collapses exactly.
TEST(Render, SeamsAreClosedBitForBit) {
    auto edges = [](const std::string& out, const char* what) {
        const size_t at = out.find(what);
        EXPECT_NE(at, std::string::npos) << out;
        return at == std::string::npos ? -1L : std::atol(out.c_str() + at + std::strlen(what));
    };
    const Outcome torus = shapesc("render " + std::string(SHAPES_SOURCE_DIR) +
                                      "/tests/in/torus.shape --width 64 --height 64 --check-edges "
                                      "-o " +
                                      out_path("torus_edges.png"),
                                  "torus_edges");
    ASSERT_EQ(torus.status, 0) << torus.err;
    EXPECT_GT(edges(torus.out, "edges: "), 10000);
    EXPECT_EQ(edges(torus.out, ", open "), 0);
    EXPECT_EQ(edges(torus.out, "collapsed "), 0);
    const Outcome sphere =
        shapesc("render " + sample("sphere.shape") +
                    " --width 64 --height 64 --edge 0.5 --n 3 --check-edges -o " +
                    out_path("sphere_edges.png"),
                "sphere_edges");
    ASSERT_EQ(sphere.status, 0) << sphere.err;
    const double pi = 3.14159265358979323846;
    const long k = long(std::ceil(std::hypot(pi, 2 * pi) / 0.5));
    EXPECT_EQ(edges(sphere.out, ", open "), k * 3);
}

// Seen from above the pole (theta = 0), where the generated normal is
// 0 / 0: the fragment shader takes the triangle's own normal there, so no
// pixel of the sphere is black (before, the pole's triangles were: 6 pixels).
TEST(Render, PoleIsShaded) {
    const Outcome r =
        shapesc("render " + sample("sphere.shape") + " --width 200 --height 200 --view 0,89.9 -o " +
                    out_path("pole.png"),
                "pole");
    ASSERT_EQ(r.status, 0) << r.err;
    const auto f = load(out_path("pole.png"));
    size_t dark = 0;
    for (size_t p = 0; p < f.rgba.size() / 4; ++p)
        dark += f.rgba[4 * p] < 40 && f.rgba[4 * p + 1] < 40 && f.rgba[4 * p + 2] < 40;
    EXPECT_GT(covered(f), 0.15);
    EXPECT_EQ(dark, 0u);
}

// The reported geometric error is the chord error of the drawn triangles:
// second order in the mesh triangles' size, so halving --edge quarters it,
// and --edge 1 --n 2 draws what --edge 0.5 --n 1 does.
TEST(Render, GeometricErrorIsSecondOrderInTheEdge) {
    auto max_error = [](const std::string& args, const std::string& tag) {
        const Outcome r = shapesc("render " + std::string(SHAPES_SOURCE_DIR) +
                                      "/tests/in/torus.shape --width 32 --height 32 " + args +
                                      " -o " + out_path(tag + ".png"),
                                  tag);
        EXPECT_EQ(r.status, 0) << r.err;
        const size_t at = r.out.find("geometric error: max ");
        EXPECT_NE(at, std::string::npos) << r.out;
        return at == std::string::npos ? -1.0 : std::atof(r.out.c_str() + at + 21);
    };
    const double coarse = max_error("--edge 0.5 --n 1", "err_coarse");
    const double fine = max_error("--edge 0.25 --n 1", "err_fine");
    const double mesh = max_error("--edge 1 --n 2", "err_mesh");
    EXPECT_GT(fine, 0);
    EXPECT_GT(coarse / fine, 3.5);
    EXPECT_LT(coarse / fine, 4.5);
    EXPECT_NEAR(mesh / coarse, 1.0, 0.05);
}

// Every patch of a model with hundreds of them is drawn (the vertex
// shader's output through transform feedback): the dispatch on the patch
// index is a binary search, where llvmpipe ran a switch of that size wrongly
// and left every patch from about the 80th at a point (63 of wheel0's 161).
TEST(Render, EveryPatchOfALargeModelIsDrawn) {
    for (const char* model : {"wheel0.shape", "gear.shape"}) {
        const Outcome r = shapesc("render " + sample(model) +
                                      " --untrimmed --width 32 --height 32 --edge 1 --n 1 "
                                      "--check-edges -o " +
                                      out_path("all_patches.png"),
                                  "all_patches");
        ASSERT_EQ(r.status, 0) << r.err;
        EXPECT_NE(r.out.find("patches drawn as a single point: 0 of"), std::string::npos)
            << model << ": " << r.out;
    }
}

// A CSG object is baked and drawn trimmed: its dropped patches are not
// drawn, so the trimmed picture differs from the debugging view of every
// patch uncut (--untrimmed, labelled as such).
TEST(Render, CsgObjectIsDrawnTrimmed) {
    const Outcome r = shapesc("render " + sample("wheel0.shape") + " --width 160 --height 120 -o " +
                                  out_path("w0.png"),
                              "w0");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("CSG: 161 patches (13 whole, 48 trimmed, 100 dropped)"), std::string::npos)
        << r.out;
    const Outcome u = shapesc("render " + sample("wheel0.shape") +
                                  " --untrimmed --width 160 --height 120 -o " + out_path("w0u.png"),
                              "w0u");
    EXPECT_EQ(u.status, 0) << u.err;
    EXPECT_NE(u.err.find("untrimmed"), std::string::npos) << u.err;
    const auto trimmed = load(out_path("w0.png")), untrimmed = load(out_path("w0u.png"));
    EXPECT_GT(covered(trimmed), 0.05);
    // The bolts' cylinders, drawn whole, stick out of the untrimmed wheel.
    EXPECT_GT(compare(trimmed, untrimmed).over, 0.01); // 0.024 measured at 160 x 120
}

// The crack checker on the vertex shader's own output (transform feedback)
// of CSG results: along the intersection curves, where two surfaces meet,
// no edge between two curve points is open: both surfaces draw the same
// curve points, bit for bit. (This is narrower than watertight: open edges
// elsewhere, between glued patches of one solid, are counted but not
// asserted; lang-spec/render.md, Known limits.)
TEST(Render, NoOpenEdgeAlongTheCsgCurves) {
    for (const std::string& model :
         {std::string(SHAPES_SOURCE_DIR) + "/tests/bake/sphere_cylinder.shape",
          sample("gear.shape"), sample("wheel0.shape")}) {
        const Outcome r = shapesc("render " + model + " --width 64 --height 48 --check-edges -o " +
                                      out_path("seams.png"),
                                  "seams");
        ASSERT_EQ(r.status, 0) << r.err;
        EXPECT_NE(r.out.find("open edges along the CSG curves (both ends curve points): 0\n"),
                  std::string::npos)
            << model << "\n"
            << r.out;
        EXPECT_NE(r.out.find("patches drawn as a single point: 0 of"), std::string::npos) << r.out;
    }
}

TEST(Render, BadInputIsRefused) {
    EXPECT_EQ(shapesc("render x.shobj -o " + out_path("x.png"), "shobj").status, 2);
    EXPECT_EQ(
        shapesc("render " + sample("sphere.shape") + " --edge 0 -o " + out_path("x.png"), "edge")
            .status,
        2);
    EXPECT_EQ(
        shapesc("render " + sample("sphere.shape") + " --view 10 -o " + out_path("x.png"), "view")
            .status,
        2);
    const Outcome missing = shapesc("render nowhere.shape -o " + out_path("x.png"), "missing");
    EXPECT_EQ(missing.status, 1);
    EXPECT_NE(missing.err.find("nowhere.shape"), std::string::npos);
}

// The window (shapesc view, GLFW) under Xvfb: it opens, draws, reads its
// frame back and closes; the frame is the offscreen golden's (the same
// renderer, llvmpipe, through GLX instead of OSMesa), within the tolerance.
TEST(Window, OpensDrawsReadsBackAndCloses) {
    ASSERT_EQ(std::system("command -v xvfb-run > /dev/null"), 0)
        << "xvfb-run is missing (scripts/install-deps.sh installs xvfb)";
    const std::string png = out_path("window_torus.png");
    std::filesystem::remove(png);
    const std::string cmd = "xvfb-run -a -s '-screen 0 640x480x24' " + std::string(SHAPESC_PATH) +
                            " view " + std::string(SHAPES_SOURCE_DIR) +
                            "/tests/in/torus.shape --width 320 --height 240 --frames 2 "
                            "--screenshot " +
                            png + " > " + out_path("window.stdout") + " 2>&1";
    const int s = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(s) && WEXITSTATUS(s) == 0) << cmd;
    ASSERT_TRUE(std::filesystem::exists(png));
    const auto f = load(png);
    EXPECT_EQ(f.width, 320);
    EXPECT_EQ(f.height, 240);
    const Difference d =
        compare(f, load(std::string(SHAPES_SOURCE_DIR) + "/tests/render/golden/torus.png"));
    EXPECT_LE(d.over, 0.005) << d.over;
    EXPECT_LE(d.mean, 1.5) << d.mean;
}

TEST(Window, NoDisplayIsAClearError) {
    const Outcome r = shapesc("view " + sample("sphere.shape") + " --frames 1", "nodisplay");
    if (std::getenv("DISPLAY")) GTEST_SKIP() << "a display is set";
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("xvfb-run"), std::string::npos) << r.err;
}
