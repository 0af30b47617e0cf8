// The player in a window (GLFW). Entry points come from glfwGetProcAddress,
// so the calls go to the window's context even where libOSMesa is linked
// into the same program (both use Mesa's shared glapi; nothing here calls a
// GL symbol directly).
#include "renderer.hpp"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

namespace shapes::player {

namespace {

void* glfw_loader(const char* name) {
    return reinterpret_cast<void*>(glfwGetProcAddress(name));
}

struct Input {
    View view;
    Density density;
    bool wireframe = false, rebuild = false, dragging = false;
    double x = 0, y = 0;
};

void on_key(GLFWwindow* w, int key, int, int action, int) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    Input& in = *static_cast<Input*>(glfwGetWindowUserPointer(w));
    switch (key) {
    case GLFW_KEY_ESCAPE:
        glfwSetWindowShouldClose(w, GLFW_TRUE);
        break;
    case GLFW_KEY_RIGHT_BRACKET:
        in.density.edge = std::max(1.0 / 1024, 0.5 * in.density.edge);
        in.rebuild = true;
        break;
    case GLFW_KEY_LEFT_BRACKET:
        in.density.edge = std::min(64.0, 2.0 * in.density.edge);
        in.rebuild = true;
        break;
    case GLFW_KEY_N:
        in.density.n = std::min(64, in.density.n + 1);
        in.rebuild = true;
        break;
    case GLFW_KEY_M:
        in.density.n = std::max(1, in.density.n - 1);
        in.rebuild = true;
        break;
    case GLFW_KEY_W:
        in.wireframe = !in.wireframe;
        break;
    default:
        break;
    }
}

void on_button(GLFWwindow* w, int button, int action, int) {
    Input& in = *static_cast<Input*>(glfwGetWindowUserPointer(w));
    if (button == GLFW_MOUSE_BUTTON_LEFT) in.dragging = action == GLFW_PRESS;
    glfwGetCursorPos(w, &in.x, &in.y);
}

void on_move(GLFWwindow* w, double x, double y) {
    Input& in = *static_cast<Input*>(glfwGetWindowUserPointer(w));
    if (in.dragging) {
        in.view.azimuth_deg -= 0.4 * (x - in.x);
        in.view.elevation_deg = std::clamp(in.view.elevation_deg + 0.4 * (y - in.y), -89.0, 89.0);
    }
    in.x = x;
    in.y = y;
}

void on_scroll(GLFWwindow* w, double, double dy) {
    Input& in = *static_cast<Input*>(glfwGetWindowUserPointer(w));
    in.view.distance *= std::pow(0.9, dy);
}

struct Glfw {
    bool ok = false;
    Glfw() { ok = glfwInit() == GLFW_TRUE; }
    ~Glfw() {
        if (ok) glfwTerminate();
    }
};

} // namespace

bool run_window(const WindowOptions& o, const Rebuild& rebuild, Stats& stats, std::string& error) {
    Glfw glfw;
    if (!glfw.ok) {
        error = "GLFW could not start (no display? run under xvfb-run -a)";
        return false;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    GLFWwindow* window = glfwCreateWindow(o.width, o.height, o.title.c_str(), nullptr, nullptr);
    if (!window) {
        error = "no OpenGL 4.5 core window (GLFW)";
        return false;
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(0);
    Gl gl;
    std::string missing;
    if (!gl.load(glfw_loader, missing)) {
        glfwDestroyWindow(window);
        error = "the window's context has no " + missing;
        return false;
    }
    const char* renderer = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
    const char* version = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
    stats.renderer = renderer ? renderer : "";
    stats.version = version ? version : "";

    Input in;
    in.view = o.view;
    in.density = o.density;
    in.wireframe = o.wireframe;
    glfwSetWindowUserPointer(window, &in);
    glfwSetKeyCallback(window, on_key);
    glfwSetMouseButtonCallback(window, on_button);
    glfwSetCursorPosCallback(window, on_move);
    glfwSetScrollCallback(window, on_scroll);

    std::unique_ptr<Renderer> r;
    DrawScene scene;
    double est = 0;
    auto build = [&]() {
        DrawScene next;
        double next_error = 0;
        if (!rebuild(in.density, next, next_error, error)) return false;
        auto fresh = std::make_unique<Renderer>(gl);
        if (!fresh->init(next, error)) return false;
        r = std::move(fresh);
        scene = std::move(next);
        est = next_error;
        if (!(in.view.distance > 0)) in.view.distance = framing_distance(scene.radius);
        return true;
    };
    bool ok = build();
    int frame = 0;
    double ms = 0;
    auto last_title = std::chrono::steady_clock::now();
    while (ok && !glfwWindowShouldClose(window)) {
        if (in.rebuild) {
            in.rebuild = false;
            ok = build();
            if (!ok) break;
        }
        int w = 0, h = 0;
        glfwGetFramebufferSize(window, &w, &h);
        const auto t0 = std::chrono::steady_clock::now();
        r->draw(in.view, std::max(w, 1), std::max(h, 1), in.wireframe);
        gl.Finish();
        ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                 .count();
        ++frame;
        stats.triangles = r->triangles();
        stats.instances = r->instances();
        stats.ms_per_frame = ms;
        stats.frames_timed = frame;
        const bool last = o.frames > 0 && frame >= o.frames;
        if (last && !o.screenshot.empty()) {
            Frame f;
            f.width = w;
            f.height = h;
            std::vector<uint8_t> rows(size_t(w) * size_t(h) * 4);
            gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
            gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
            f.rgba.resize(rows.size());
            const size_t row = size_t(w) * 4;
            for (int y = 0; y < h; ++y)
                std::copy_n(rows.data() + size_t(h - 1 - y) * row, row,
                            f.rgba.data() + size_t(y) * row);
            ok = write_png(o.screenshot, f, error);
        }
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last_title).count() > 0.25 || frame == 1) {
            last_title = now;
            char rate[96];
            if (scene.curve_points > 0 && scene.curve_seconds > 0)
                std::snprintf(rate, sizeof rate, "%.3g (%llu points)",
                              double(scene.curve_points) / scene.curve_seconds,
                              (unsigned long long)scene.curve_points);
            else
                std::snprintf(rate, sizeof rate, "none (no CSG curves)");
            char title[600];
            std::snprintf(title, sizeof title,
                          "%s  |  %llu triangles (edge %g, n %d)  |  %.1f ms/frame  |  curve "
                          "points/s: %s  |  est. error %.3g",
                          o.title.c_str(), (unsigned long long)r->triangles(), in.density.edge,
                          in.density.n, ms, rate, est);
            glfwSetWindowTitle(window, title);
        }
        glfwSwapBuffers(window);
        glfwPollEvents();
        if (last) break;
    }
    r.reset();
    glfwDestroyWindow(window);
    return ok;
}

} // namespace shapes::player
