// The instanced draws. Attribute locations and uniform blocks are those of
// the generated shaders (compiler/back/glsl.cpp): 0 bary (per vertex of the
// instance mesh), 1-3 p0 p1 p2 and 4 patch_id (per instance), and for CSG
// objects 5-7 q0 q1 q2 (curve corners' 3D points) and 8 trim (the corner
// mask and the normal's flip, as floats; 0 0 where not set); block
// Transform at binding 0 (model, view_projection, normal_matrix), Lighting
// at binding 1 (light_direction, eye_position, base_color), std140.
#include "renderer.hpp"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>
#include <cstddef>

namespace shapes::player {

namespace {

// A shader's or a program's info log (get: glGetShaderiv or glGetProgramiv,
// read: the matching glGet*InfoLog).
template <class Get, class Read> std::string info_log(GLuint object, Get get, Read read) {
    GLint n = 0;
    get(object, GL_INFO_LOG_LENGTH, &n);
    std::string log(size_t(n > 0 ? n : 1), '\0');
    read(object, GLsizei(log.size()), nullptr, log.data());
    return log.c_str();
}

bool compile(const Gl& gl, GLenum stage, const std::string& text, GLuint& out, std::string& error) {
    out = gl.CreateShader(stage);
    const char* src = text.c_str();
    gl.ShaderSource(out, 1, &src, nullptr);
    gl.CompileShader(out);
    GLint ok = 0;
    gl.GetShaderiv(out, GL_COMPILE_STATUS, &ok);
    if (ok) return true;
    error = std::string(stage == GL_VERTEX_SHADER ? "vertex" : "fragment") +
            " shader does not compile: " + info_log(out, gl.GetShaderiv, gl.GetShaderInfoLog);
    return false;
}

// Links vs and fs into a program; with capture, the vertex outputs
// world_position and world_normal are recorded by transform feedback.
bool link(const Gl& gl, const std::string& vs_text, const std::string& fs_text, bool capture,
          GLuint& program, std::string& error) {
    GLuint vs = 0, fs = 0;
    const bool ok = compile(gl, GL_VERTEX_SHADER, vs_text, vs, error) &&
                    compile(gl, GL_FRAGMENT_SHADER, fs_text, fs, error);
    if (!ok) {
        if (vs) gl.DeleteShader(vs);
        if (fs) gl.DeleteShader(fs);
        return false;
    }
    program = gl.CreateProgram();
    gl.AttachShader(program, vs);
    gl.AttachShader(program, fs);
    if (capture) {
        const char* varyings[] = {"world_position", "world_normal"};
        gl.TransformFeedbackVaryings(program, 2, varyings, GL_INTERLEAVED_ATTRIBS);
    }
    gl.LinkProgram(program);
    gl.DeleteShader(vs);
    gl.DeleteShader(fs);
    GLint linked = 0;
    gl.GetProgramiv(program, GL_LINK_STATUS, &linked);
    if (linked) return true;
    error = "the shaders do not link: " + info_log(program, gl.GetProgramiv, gl.GetProgramInfoLog);
    return false;
}

// The baseline's vertex shader: a captured vertex as it is, in the
// generated shaders' interface (locations and the Transform block).
const char* kStaticVertex = R"(#version 450 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(std140, binding = 0) uniform Transform {
    mat4 model;
    mat4 view_projection;
    mat4 normal_matrix;
};
layout(location = 0) out vec3 world_position;
layout(location = 1) out vec3 world_normal;
layout(location = 2) out vec2 uv;
void main() {
    gl_Position = view_projection * vec4(position, 1.0);
    world_position = position;
    world_normal = normal;
    uv = vec2(0.0);
}
)";

constexpr double kFieldOfView = 35.0; // degrees, vertical

} // namespace

double framing_distance(double radius) {
    return 1.15 * (radius > 0 ? radius : 1.0) /
           std::sin(0.5 * kFieldOfView * 3.14159265358979323846 / 180);
}

Renderer::~Renderer() {
    if (program_) gl_.DeleteProgram(program_);
    if (static_program_) gl_.DeleteProgram(static_program_);
    for (Batch& b : batches_) {
        GLuint buffers[2] = {b.mesh_vbo, b.instance_vbo};
        gl_.DeleteBuffers(2, buffers);
        if (b.vao) gl_.DeleteVertexArrays(1, &b.vao);
    }
    GLuint buffers[3] = {ubo_[0], ubo_[1], static_vbo_};
    gl_.DeleteBuffers(3, buffers);
    if (static_vao_) gl_.DeleteVertexArrays(1, &static_vao_);
}

bool Renderer::init(const DrawScene& scene, std::string& error) {
    scene_ = scene;
    if (!link(gl_, scene.vertex_glsl, scene.fragment_glsl, true, program_, error)) return false;
    const std::vector<std::array<float, 3>> nnn = tess::instance_mesh_nnn(scene.n);
    std::vector<std::array<float, 3>> nn1;
    if (!scene.trimmed_nn1.empty()) nn1 = tess::instance_mesh_nn1(scene.n);
    instance_count_ = triangles_ = 0;
    // A batch: its mesh at attribute 0, the instances' corners at 1-3 and
    // patch at 4 (the SamplingTriangle at `base` in each element of `stride`
    // bytes), and with `trimmed` the explicit corners at 5-7 and the mask and
    // flip at 8.
    auto batch = [&](const std::vector<std::array<float, 3>>& mesh, const void* data, size_t count,
                     size_t stride, bool trimmed) {
        if (count == 0) return;
        Batch b;
        b.mesh_vertices = GLsizei(mesh.size());
        b.instances = GLsizei(count);
        gl_.GenVertexArrays(1, &b.vao);
        gl_.BindVertexArray(b.vao);
        gl_.GenBuffers(1, &b.mesh_vbo);
        gl_.BindBuffer(GL_ARRAY_BUFFER, b.mesh_vbo);
        gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(mesh.size() * sizeof(mesh[0])), mesh.data(),
                       GL_STATIC_DRAW);
        gl_.EnableVertexAttribArray(0);
        gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(mesh[0]), nullptr);
        gl_.GenBuffers(1, &b.instance_vbo);
        gl_.BindBuffer(GL_ARRAY_BUFFER, b.instance_vbo);
        gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(count * stride), data, GL_STATIC_DRAW);
        using T = tess::SamplingTriangle;
        for (int c = 0; c < 3; ++c) {
            gl_.EnableVertexAttribArray(GLuint(1 + c));
            gl_.VertexAttribPointer(
                GLuint(1 + c), 2, GL_FLOAT, GL_FALSE, GLsizei(stride),
                reinterpret_cast<const void*>(offsetof(T, p) + c * 2 * sizeof(float)));
            gl_.VertexAttribDivisor(GLuint(1 + c), 1);
        }
        gl_.EnableVertexAttribArray(4);
        gl_.VertexAttribIPointer(4, 1, GL_INT, GLsizei(stride),
                                 reinterpret_cast<const void*>(offsetof(T, patch)));
        gl_.VertexAttribDivisor(4, 1);
        if (trimmed) {
            using E = tess::ExplicitTriangle;
            for (int c = 0; c < 3; ++c) {
                gl_.EnableVertexAttribArray(GLuint(5 + c));
                gl_.VertexAttribPointer(
                    GLuint(5 + c), 3, GL_FLOAT, GL_FALSE, GLsizei(stride),
                    reinterpret_cast<const void*>(offsetof(E, q) + c * 3 * sizeof(float)));
                gl_.VertexAttribDivisor(GLuint(5 + c), 1);
            }
            static_assert(offsetof(E, flip) == offsetof(E, mask) + sizeof(uint32_t));
            gl_.EnableVertexAttribArray(8);
            gl_.VertexAttribPointer(8, 2, GL_UNSIGNED_INT, GL_FALSE, GLsizei(stride),
                                    reinterpret_cast<const void*>(offsetof(E, mask)));
            gl_.VertexAttribDivisor(8, 1);
        }
        batches_.push_back(b);
        instance_count_ += count;
        triangles_ += uint64_t(count) * uint64_t(mesh.size() / 3);
    };
    batch(nnn, scene.instances.data(), scene.instances.size(), sizeof(tess::SamplingTriangle),
          false);
    batch(nnn, scene.trimmed_nnn.data(), scene.trimmed_nnn.size(), sizeof(tess::ExplicitTriangle),
          true);
    batch(nn1, scene.trimmed_nn1.data(), scene.trimmed_nn1.size(), sizeof(tess::ExplicitTriangle),
          true);

    gl_.GenBuffers(2, ubo_);
    for (int i = 0; i < 2; ++i) {
        gl_.BindBuffer(GL_UNIFORM_BUFFER, ubo_[i]);
        gl_.BufferData(GL_UNIFORM_BUFFER, i == 0 ? 3 * 64 : 3 * 16, nullptr, GL_DYNAMIC_DRAW);
        gl_.BindBufferBase(GL_UNIFORM_BUFFER, GLuint(i), ubo_[i]);
    }
    gl_.BindVertexArray(0);
    return true;
}

void Renderer::draw_batches() {
    for (const Batch& b : batches_) {
        gl_.BindVertexArray(b.vao);
        gl_.DrawArraysInstanced(GL_TRIANGLES, 0, b.mesh_vertices, b.instances);
    }
    gl_.BindVertexArray(0);
}

// The uniforms for the view, the viewport, the cleared target.
void Renderer::frame(const View& view, int width, int height, bool wireframe) {
    const double pi = 3.14159265358979323846;
    const double az = view.azimuth_deg * pi / 180, el = view.elevation_deg * pi / 180;
    const double fov = kFieldOfView * pi / 180;
    const double r = scene_.radius > 0 ? scene_.radius : 1.0;
    const double dist = view.distance > 0 ? view.distance : framing_distance(r);
    const glm::dvec3 c(scene_.center[0], scene_.center[1], scene_.center[2]);
    const glm::dvec3 dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const glm::dvec3 eye = c + dist * dir;
    const glm::dvec3 up = std::fabs(dir.z) > 0.999 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    const double near_plane = std::max(1e-6 * r, dist - 1.5 * r);
    const double far_plane = dist + 1.5 * r;
    const glm::mat4 model(1.0f);
    const glm::mat4 vp =
        glm::mat4(glm::perspective(fov, double(width) / double(height), near_plane, far_plane) *
                  glm::lookAt(eye, c, up));
    const glm::mat4 normal_matrix(1.0f); // the inverse transpose of the identity model
    float transform[48];
    for (int i = 0; i < 16; ++i) {
        transform[i] = glm::value_ptr(model)[i];
        transform[16 + i] = glm::value_ptr(vp)[i];
        transform[32 + i] = glm::value_ptr(normal_matrix)[i];
    }
    // The key light from above and behind the camera's left shoulder.
    const glm::dvec3 light = glm::normalize(dir + glm::dvec3(-0.35 * dir.y, 0.35 * dir.x, 0.6));
    const float lighting[12] = {float(light.x),  float(light.y),  float(light.z),  0.0f,
                                float(eye.x),    float(eye.y),    float(eye.z),    1.0f,
                                scene_.color[0], scene_.color[1], scene_.color[2], scene_.color[3]};
    gl_.BindBuffer(GL_UNIFORM_BUFFER, ubo_[0]);
    gl_.BufferData(GL_UNIFORM_BUFFER, sizeof transform, transform, GL_DYNAMIC_DRAW);
    gl_.BindBuffer(GL_UNIFORM_BUFFER, ubo_[1]);
    gl_.BufferData(GL_UNIFORM_BUFFER, sizeof lighting, lighting, GL_DYNAMIC_DRAW);
    gl_.BindBufferBase(GL_UNIFORM_BUFFER, 0, ubo_[0]);
    gl_.BindBufferBase(GL_UNIFORM_BUFFER, 1, ubo_[1]);

    gl_.Viewport(0, 0, width, height);
    gl_.ClearColor(0.93f, 0.93f, 0.95f, 1.0f);
    gl_.Enable(GL_DEPTH_TEST);
    gl_.DepthFunc(GL_LESS);
    gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl_.PolygonMode(GL_FRONT_AND_BACK, wireframe ? GL_LINE : GL_FILL);
}

void Renderer::draw(const View& view, int width, int height, bool wireframe) {
    frame(view, width, height, wireframe);
    gl_.UseProgram(program_);
    draw_batches();
    gl_.UseProgram(0);
}

bool Renderer::capture(std::vector<float>& out, std::string& error) {
    const size_t floats = size_t(triangles_) * 3 * 6;
    if (floats > (size_t(1) << 31) / sizeof(float)) {
        error = "too many triangles to capture at once";
        return false;
    }
    GLuint tf = 0;
    gl_.GenBuffers(1, &tf);
    gl_.BindBuffer(GL_TRANSFORM_FEEDBACK_BUFFER, tf);
    gl_.BufferData(GL_TRANSFORM_FEEDBACK_BUFFER, GLsizeiptr(floats * sizeof(float)), nullptr,
                   GL_STATIC_READ);
    gl_.BindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, tf);
    // The uniforms (world coordinates depend on the model matrix only).
    frame(View{}, 1, 1, false);
    gl_.Enable(GL_RASTERIZER_DISCARD);
    gl_.UseProgram(program_);
    gl_.BeginTransformFeedback(GL_TRIANGLES);
    draw_batches();
    gl_.EndTransformFeedback();
    gl_.UseProgram(0);
    gl_.Disable(GL_RASTERIZER_DISCARD);
    out.assign(floats, 0.0f);
    gl_.GetBufferSubData(GL_TRANSFORM_FEEDBACK_BUFFER, 0, GLsizeiptr(floats * sizeof(float)),
                         out.data());
    gl_.BindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, 0);
    gl_.DeleteBuffers(1, &tf);
    const GLenum err = gl_.GetError();
    if (err != GL_NO_ERROR) {
        error = "OpenGL error " + std::to_string(err) + " during transform feedback";
        return false;
    }
    return true;
}

bool Renderer::init_static(const std::vector<float>& captured, std::string& error) {
    if (!link(gl_, kStaticVertex, scene_.fragment_glsl, false, static_program_, error))
        return false;
    static_vertices_ = GLsizei(captured.size() / 6);
    gl_.GenVertexArrays(1, &static_vao_);
    gl_.BindVertexArray(static_vao_);
    gl_.GenBuffers(1, &static_vbo_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, static_vbo_);
    gl_.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(captured.size() * sizeof(float)), captured.data(),
                   GL_STATIC_DRAW);
    gl_.EnableVertexAttribArray(0);
    gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    gl_.EnableVertexAttribArray(1);
    gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                            reinterpret_cast<const void*>(3 * sizeof(float)));
    gl_.BindVertexArray(0);
    return true;
}

void Renderer::draw_static(const View& view, int width, int height, bool wireframe) {
    frame(view, width, height, wireframe);
    gl_.UseProgram(static_program_);
    gl_.BindVertexArray(static_vao_);
    if (static_vertices_ > 0) gl_.DrawArrays(GL_TRIANGLES, 0, static_vertices_);
    gl_.BindVertexArray(0);
    gl_.UseProgram(0);
}

} // namespace shapes::player
