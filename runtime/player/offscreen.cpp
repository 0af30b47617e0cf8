// Headless rendering through OSMesa (Mesa's llvmpipe, a core 4.5 context
// here). Only this file includes osmesa.h; the library links -lOSMesa and no
// other GL library (see gl.hpp). OSMesa's buffer is bottom-up: rows are
// flipped into the Frame.
#include "renderer.hpp"

#include <GL/osmesa.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <utility>

namespace shapes::player {

namespace {

void* osmesa_loader(const char* name) {
    return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}

struct Context {
    OSMesaContext ctx = nullptr;
    ~Context() {
        if (ctx) OSMesaDestroyContext(ctx);
    }
};

// An OSMesa 4.5 core context on a width x height buffer, current, with the
// entry points loaded; the buffer is OSMesa's (bottom-up).
struct Offscreen {
    Context c;
    std::vector<uint8_t> buffer;
    Gl gl;
    bool open(const Options& o, Stats& stats, std::string& error) {
        if (o.width <= 0 || o.height <= 0 || o.width > 16384 || o.height > 16384) {
            error = "the image size must be 1..16384 pixels on each side";
            return false;
        }
        const int attribs[] = {OSMESA_FORMAT,
                               OSMESA_RGBA,
                               OSMESA_DEPTH_BITS,
                               24,
                               OSMESA_PROFILE,
                               OSMESA_CORE_PROFILE,
                               OSMESA_CONTEXT_MAJOR_VERSION,
                               4,
                               OSMESA_CONTEXT_MINOR_VERSION,
                               5,
                               0};
        c.ctx = OSMesaCreateContextAttribs(attribs, nullptr);
        if (!c.ctx) {
            error = "OSMesa gave no OpenGL 4.5 core context (libosmesa6 with llvmpipe is needed)";
            return false;
        }
        buffer.assign(size_t(o.width) * size_t(o.height) * 4, 0);
        if (!OSMesaMakeCurrent(c.ctx, buffer.data(), GL_UNSIGNED_BYTE, o.width, o.height)) {
            error = "OSMesaMakeCurrent failed";
            return false;
        }
        std::string missing;
        if (!gl.load(osmesa_loader, missing)) {
            error = "the OSMesa context has no " + missing;
            return false;
        }
        const char* renderer = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
        const char* version = reinterpret_cast<const char*>(gl.GetString(GL_VERSION));
        stats.renderer = renderer ? renderer : "";
        stats.version = version ? version : "";
        return true;
    }
};

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The scene's instance streams uploaded into fresh buffers and discarded
// (the per-object upload of the paper's player, section 5): the same
// glBufferData calls as Renderer::init, finished. The bytes uploaded.
uint64_t upload_instances(const Gl& gl, const DrawScene& scene) {
    const std::pair<const void*, size_t> streams[3] = {
        {scene.instances.data(), scene.instances.size() * sizeof(tess::SamplingTriangle)},
        {scene.trimmed_nnn.data(), scene.trimmed_nnn.size() * sizeof(tess::ExplicitTriangle)},
        {scene.trimmed_nn1.data(), scene.trimmed_nn1.size() * sizeof(tess::ExplicitTriangle)}};
    GLuint buffers[3] = {0, 0, 0};
    gl.GenBuffers(3, buffers);
    uint64_t bytes = 0;
    for (int i = 0; i < 3; ++i) {
        if (streams[i].second == 0) continue;
        gl.BindBuffer(GL_ARRAY_BUFFER, buffers[i]);
        gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(streams[i].second), streams[i].first,
                      GL_STREAM_DRAW);
        bytes += streams[i].second;
    }
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    gl.Finish();
    gl.DeleteBuffers(3, buffers);
    return bytes;
}

} // namespace

bool render_offscreen(const DrawScene& scene, const Options& o, Frame& out, Stats& stats,
                      std::string& error) {
    Offscreen os;
    if (!os.open(o, stats, error)) return false;
    const Gl& gl = os.gl;
    {
        Renderer r(gl);
        if (!r.init(scene, error)) return false;
        r.draw(o.view, o.width, o.height, o.wireframe);
        gl.Finish();
        stats.instances = r.instances();
        stats.triangles = r.triangles();
        const GLenum err = gl.GetError();
        if (err != GL_NO_ERROR) {
            error = "OpenGL error " + std::to_string(err) + " while drawing";
            return false;
        }
        // The frame is read back now; the timed frames after it are the same.
        out.width = o.width;
        out.height = o.height;
        out.rgba.resize(os.buffer.size());
        const size_t row = size_t(o.width) * 4;
        for (int y = 0; y < o.height; ++y)
            std::copy_n(os.buffer.data() + size_t(o.height - 1 - y) * row, row,
                        out.rgba.data() + size_t(y) * row);
        if (o.timed_frames > 0) {
            const auto t0 = std::chrono::steady_clock::now();
            for (int f = 0; f < o.timed_frames; ++f) {
                r.draw(o.view, o.width, o.height, o.wireframe);
                gl.Finish();
            }
            stats.ms_per_frame = ms_since(t0) / o.timed_frames;
            stats.frames_timed = o.timed_frames;
        }
    }
    return true;
}

bool measure_offscreen(const DrawScene& scene, const Options& o, int frames, bool keep_capture,
                       Measurement& m, Stats& stats, std::string& error) {
    Offscreen os;
    if (!os.open(o, stats, error)) return false;
    const Gl& gl = os.gl;
    Renderer r(gl);
    if (!r.init(scene, error)) return false;
    stats.instances = r.instances();
    stats.triangles = m.triangles = r.triangles();
    std::vector<float> captured;
    auto t0 = std::chrono::steady_clock::now();
    if (!r.capture(captured, error)) return false;
    m.capture_ms = ms_since(t0);
    if (frames <= 0) { // the capture alone (shapesc render --check-edges)
        if (keep_capture) m.captured = std::move(captured);
        return true;
    }
    if (!r.init_static(captured, error)) return false;
    // One frame of each first (shader compilation, first touch), then
    // alternating frames, each timed on its own.
    r.draw(o.view, o.width, o.height, o.wireframe);
    r.draw_static(o.view, o.width, o.height, o.wireframe);
    gl.Finish();
    m.frames = frames;
    for (int f = 0; f < frames; ++f) {
        t0 = std::chrono::steady_clock::now();
        m.upload_bytes = upload_instances(gl, scene);
        m.upload_ms += ms_since(t0);
        t0 = std::chrono::steady_clock::now();
        r.draw(o.view, o.width, o.height, o.wireframe);
        gl.Finish();
        m.instanced_ms += ms_since(t0);
        t0 = std::chrono::steady_clock::now();
        r.draw_static(o.view, o.width, o.height, o.wireframe);
        gl.Finish();
        m.static_ms += ms_since(t0);
    }
    if (frames > 0) {
        m.instanced_ms /= frames;
        m.static_ms /= frames;
        m.upload_ms /= frames;
    }
    const GLenum err = gl.GetError();
    if (err != GL_NO_ERROR) {
        error = "OpenGL error " + std::to_string(err) + " while measuring";
        return false;
    }
    if (keep_capture) m.captured = std::move(captured);
    return true;
}

} // namespace shapes::player
