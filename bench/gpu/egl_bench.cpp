// egl_bench: the instancing player (runtime/player's Renderer) on a real GPU
// through EGL, headless (no window system): the EGL devices are enumerated
// (EGL_EXT_device_enumeration, EGL_EXT_platform_device), the first one whose
// OpenGL 4.5 core context is not a software renderer is used, and every model
// is drawn into a framebuffer object, frames alternating between the
// instanced draw and the static vertex buffer of the same captured
// triangles, as player_bench does on OSMesa (bench/player/README.md).
//
//   egl_bench --probe             lists the devices; exit 0 with a GPU, 3 without
//   egl_bench [--frames F] [--width W] [--height H] [--edge L] [--n N]
//             [--software] MODEL.shape ...
//
// --software accepts a software renderer (llvmpipe), to test this program
// where there is no GPU; its figures are then not GPU figures and say so.
// The player's GL calls all go through the entry points loaded from the
// context (gl.hpp), here by eglGetProcAddress; this file adds only the
// framebuffer object calls, loaded the same way.
#include "driver/render_command.hpp"
#include "renderer.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

using shapes::player::Gl;

void* egl_loader(const char* name) {
    return reinterpret_cast<void*>(eglGetProcAddress(name));
}

bool software(const std::string& renderer) {
    for (const char* s : {"llvmpipe", "softpipe", "swrast", "Software", "SwiftShader"})
        if (renderer.find(s) != std::string::npos) return true;
    return false;
}

// One EGL display with a current OpenGL 4.5 core context and an FBO of
// width x height (RGBA8 and 24-bit depth renderbuffers), bound.
struct Context {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    EGLSurface surface = EGL_NO_SURFACE;
    Gl gl;
    std::string renderer, version, vendor;
    GLuint fbo = 0, rb[2] = {0, 0};
    PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers = nullptr;
    PFNGLDELETERENDERBUFFERSPROC DeleteRenderbuffers = nullptr;

    ~Context() {
        if (context != EGL_NO_CONTEXT) {
            if (fbo) DeleteFramebuffers(1, &fbo);
            if (rb[0]) DeleteRenderbuffers(2, rb);
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            eglDestroyContext(display, context);
        }
        if (surface != EGL_NO_SURFACE) eglDestroySurface(display, surface);
        if (display != EGL_NO_DISPLAY) eglTerminate(display);
    }

    bool open(EGLDisplay d, int width, int height, std::string& error) {
        display = d;
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display, &major, &minor)) {
            error = "eglInitialize failed";
            display = EGL_NO_DISPLAY;
            return false;
        }
        const char* v = eglQueryString(display, EGL_VENDOR);
        vendor = v ? v : "";
        if (!eglBindAPI(EGL_OPENGL_API)) {
            error = "the display has no desktop OpenGL (eglBindAPI)";
            return false;
        }
        const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                         EGL_PBUFFER_BIT,
                                         EGL_RENDERABLE_TYPE,
                                         EGL_OPENGL_BIT,
                                         EGL_RED_SIZE,
                                         8,
                                         EGL_GREEN_SIZE,
                                         8,
                                         EGL_BLUE_SIZE,
                                         8,
                                         EGL_DEPTH_SIZE,
                                         24,
                                         EGL_NONE};
        EGLConfig config = nullptr;
        EGLint configs = 0;
        // A pbuffer config if there is one; else any OpenGL config, drawn
        // surfaceless (EGL_KHR_surfaceless_context): the FBO is the target.
        if (!eglChooseConfig(display, config_attribs, &config, 1, &configs) || configs == 0) {
            const EGLint any[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
            if (!eglChooseConfig(display, any, &config, 1, &configs) || configs == 0) {
                error = "no EGL config with OpenGL";
                return false;
            }
        } else {
            const EGLint pbuffer[] = {EGL_WIDTH, 16, EGL_HEIGHT, 16, EGL_NONE};
            surface = eglCreatePbufferSurface(display, config, pbuffer);
        }
        const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                          4,
                                          EGL_CONTEXT_MINOR_VERSION,
                                          5,
                                          EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                          EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                          EGL_NONE};
        context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
        if (context == EGL_NO_CONTEXT) {
            error = "no OpenGL 4.5 core context (eglCreateContext)";
            return false;
        }
        if (!eglMakeCurrent(display, surface, surface, context)) {
            error = "eglMakeCurrent failed";
            return false;
        }
        std::string missing;
        if (!gl.load(egl_loader, missing)) {
            error = "the context has no " + missing;
            return false;
        }
        const char* r = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
        const char* ver = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
        renderer = r ? r : "";
        version = ver ? ver : "";
        auto GenFramebuffers =
            reinterpret_cast<PFNGLGENFRAMEBUFFERSPROC>(egl_loader("glGenFramebuffers"));
        auto BindFramebuffer =
            reinterpret_cast<PFNGLBINDFRAMEBUFFERPROC>(egl_loader("glBindFramebuffer"));
        auto GenRenderbuffers =
            reinterpret_cast<PFNGLGENRENDERBUFFERSPROC>(egl_loader("glGenRenderbuffers"));
        auto BindRenderbuffer =
            reinterpret_cast<PFNGLBINDRENDERBUFFERPROC>(egl_loader("glBindRenderbuffer"));
        auto RenderbufferStorage =
            reinterpret_cast<PFNGLRENDERBUFFERSTORAGEPROC>(egl_loader("glRenderbufferStorage"));
        auto FramebufferRenderbuffer = reinterpret_cast<PFNGLFRAMEBUFFERRENDERBUFFERPROC>(
            egl_loader("glFramebufferRenderbuffer"));
        auto CheckFramebufferStatus = reinterpret_cast<PFNGLCHECKFRAMEBUFFERSTATUSPROC>(
            egl_loader("glCheckFramebufferStatus"));
        DeleteFramebuffers =
            reinterpret_cast<PFNGLDELETEFRAMEBUFFERSPROC>(egl_loader("glDeleteFramebuffers"));
        DeleteRenderbuffers =
            reinterpret_cast<PFNGLDELETERENDERBUFFERSPROC>(egl_loader("glDeleteRenderbuffers"));
        if (!GenFramebuffers || !BindFramebuffer || !GenRenderbuffers || !BindRenderbuffer ||
            !RenderbufferStorage || !FramebufferRenderbuffer || !CheckFramebufferStatus ||
            !DeleteFramebuffers || !DeleteRenderbuffers) {
            error = "the context has no framebuffer objects";
            return false;
        }
        GenFramebuffers(1, &fbo);
        BindFramebuffer(GL_FRAMEBUFFER, fbo);
        GenRenderbuffers(2, rb);
        BindRenderbuffer(GL_RENDERBUFFER, rb[0]);
        RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
        FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
        BindRenderbuffer(GL_RENDERBUFFER, rb[1]);
        RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
        FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
        if (CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            error = "the framebuffer object is not complete";
            return false;
        }
        return true;
    }
};

// The EGL displays to try: one per enumerated device, else the default.
std::vector<EGLDisplay> displays(std::string& note) {
    std::vector<EGLDisplay> out;
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const std::string ext = client ? client : "";
    auto query = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(egl_loader("eglQueryDevicesEXT"));
    auto platform =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(egl_loader("eglGetPlatformDisplayEXT"));
    if (ext.find("EGL_EXT_device_enumeration") != std::string::npos &&
        ext.find("EGL_EXT_platform_device") != std::string::npos && query && platform) {
        EGLDeviceEXT devices[16];
        EGLint count = 0;
        if (query(16, devices, &count))
            for (EGLint i = 0; i < count; ++i) {
                EGLDisplay d = platform(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
                if (d != EGL_NO_DISPLAY) out.push_back(d);
            }
        note = std::to_string(count) + " EGL device(s)";
    } else {
        note = "no EGL device enumeration (client extensions: " + ext + ")";
    }
    if (out.empty()) {
        EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
        if (d != EGL_NO_DISPLAY) out.push_back(d);
    }
    return out;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

int main(int argc, char** argv) {
    int frames = 20, width = 800, height = 600, n = 4;
    double edge = 0.25;
    bool probe = false, allow_software = false;
    std::vector<std::string> models;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "egl_bench: %s needs a value\n", a.c_str());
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
        else if (a == "--probe")
            probe = true;
        else if (a == "--software")
            allow_software = true;
        else if (a == "--help") {
            std::printf("usage: egl_bench --probe | [--frames F] [--width W] [--height H] "
                        "[--edge L] [--n N] [--software] MODEL.shape ...\n");
            return 0;
        } else
            models.push_back(a);
    }
    if (!probe && models.empty()) {
        std::fprintf(stderr, "egl_bench: no model (see --help)\n");
        return 2;
    }
    if (frames < 1 || width < 1 || height < 1) {
        std::fprintf(stderr, "egl_bench: --frames, --width and --height must be positive\n");
        return 2;
    }

    // The first device with a hardware renderer (or, with --software, any).
    std::string note;
    const std::vector<EGLDisplay> candidates = displays(note);
    std::printf("egl_bench: %s\n", note.c_str());
    std::unique_ptr<Context> chosen;
    bool found = false, hardware = false;
    for (EGLDisplay d : candidates) {
        auto c = std::make_unique<Context>();
        std::string error;
        const bool ok = c->open(d, width, height, error);
        std::printf("  %s: %s%s%s\n", c->vendor.empty() ? "(no vendor)" : c->vendor.c_str(),
                    ok ? c->renderer.c_str() : error.c_str(), ok ? ", " : "",
                    ok ? c->version.c_str() : "");
        if (ok && (allow_software || !software(c->renderer))) {
            found = true;
            hardware = hardware || !software(c->renderer);
            if (!probe) {
                chosen = std::move(c); // stays current
                break;
            }
        }
    }
    if (!found) {
        std::printf("egl_bench: no GPU: no EGL device gives a hardware OpenGL 4.5 core context "
                    "(%s)\n",
                    candidates.empty() ? "no EGL display at all" : "only software renderers");
        return 3;
    }
    if (probe) {
        std::printf("egl_bench: %s\n",
                    hardware ? "a GPU is present" : "no GPU, a software renderer (--software)");
        return 0;
    }
    const Context& ctx = *chosen;
    const bool is_software = software(ctx.renderer);
    std::printf("egl_bench: drawing on %s (%s)%s; %d frames of each kind at %dx%d, edge %g, n %d\n",
                ctx.renderer.c_str(), ctx.version.c_str(),
                is_software ? " -- a SOFTWARE renderer, not a GPU figure" : "", frames, width,
                height, edge, n);
    std::printf("%-10s %11s %10s %10s %6s %10s %10s\n", "model", "triangles", "inst ms",
                "static ms", "ratio", "inst Mt/s", "stat Mt/s");
    int status = 0;
    for (const std::string& model : models) {
        shapes::driver::RenderRequest rq;
        rq.model.input = model;
        rq.model.front.stdlib_dir = SHAPES_STDLIB_DIR;
        rq.edge = edge;
        rq.n = n;
        shapes::player::DrawScene scene;
        shapes::driver::DrawSummary summary;
        if (shapes::driver::prepare_draw(rq, scene, summary) != 0) {
            status = 1;
            continue;
        }
        const Gl& gl = ctx.gl;
        shapes::player::Renderer r(gl);
        std::string error;
        std::vector<float> captured;
        if (!r.init(scene, error) || !r.capture(captured, error) ||
            !r.init_static(captured, error)) {
            std::fprintf(stderr, "egl_bench: %s: %s\n", model.c_str(), error.c_str());
            status = 1;
            continue;
        }
        captured.clear();
        captured.shrink_to_fit();
        // One frame of each first (shader compilation, first touch), then
        // alternating frames, each timed on its own (draw + glFinish).
        r.draw(summary.view, width, height, false);
        r.draw_static(summary.view, width, height, false);
        gl.Finish();
        double inst = 0, stat = 0;
        for (int f = 0; f < frames; ++f) {
            auto t0 = std::chrono::steady_clock::now();
            r.draw(summary.view, width, height, false);
            gl.Finish();
            inst += ms_since(t0);
            t0 = std::chrono::steady_clock::now();
            r.draw_static(summary.view, width, height, false);
            gl.Finish();
            stat += ms_since(t0);
        }
        inst /= frames;
        stat /= frames;
        const GLenum err = gl.GetError();
        if (err != GL_NO_ERROR) {
            std::fprintf(stderr, "egl_bench: %s: OpenGL error %u while drawing\n", model.c_str(),
                         unsigned(err));
            status = 1;
            continue;
        }
        std::string name = model.substr(model.find_last_of('/') + 1);
        name = name.substr(0, name.find('.'));
        const double t = double(r.triangles());
        std::printf("%-10s %11llu %10.3f %10.3f %6.2f %10.1f %10.1f\n", name.c_str(),
                    (unsigned long long)r.triangles(), inst, stat, inst / stat, t / (inst * 1e3),
                    t / (stat * 1e3));
        std::fflush(stdout);
    }
    std::printf("ms per frame: mean wall time of draw + glFinish (CPU submission included); "
                "ratio = instanced / static buffer of the same captured triangles\n");
    return status;
}
