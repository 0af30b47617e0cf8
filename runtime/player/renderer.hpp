// Drawing into whatever context is current: the shaders compiled and linked,
// the instance mesh and the instance stream uploaded, one instanced draw.
// The context (OSMesa or a window) and its loader are the caller's.
#pragma once

#include "gl.hpp"
#include "shapes/player.hpp"

#include <vector>

namespace shapes::player {

// The camera distance at which the scene's bounding sphere fills the
// renderer's field of view (View::distance 0 means this).
double framing_distance(double radius);

class Renderer {
  public:
    explicit Renderer(const Gl& gl) : gl_(gl) {}
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Compiles the shaders and uploads the meshes; false with the info log.
    bool init(const DrawScene& scene, std::string& error);
    // Draws one frame into a width x height viewport.
    void draw(const View& view, int width, int height, bool wireframe);
    // The vertex shader's output for every triangle drawn, through transform
    // feedback (nothing rasterised): per vertex world_position then
    // world_normal, 6 floats, 3 vertices a triangle, instance by instance.
    bool capture(std::vector<float>& out, std::string& error);
    // The same triangles from a prebuilt static vertex buffer (what capture
    // gave), drawn by a pass-through vertex shader with the same fragment
    // shader: the baseline the instanced draw is measured against.
    bool init_static(const std::vector<float>& captured, std::string& error);
    void draw_static(const View& view, int width, int height, bool wireframe);
    uint64_t triangles() const { return triangles_; }
    uint64_t instances() const { return instance_count_; }

  private:
    const Gl& gl_;
    DrawScene scene_;
    void frame(const View& view, int width, int height, bool wireframe);
    // One instanced draw: an instance mesh and a stream of instances.
    struct Batch {
        GLuint vao = 0, mesh_vbo = 0, instance_vbo = 0;
        GLsizei mesh_vertices = 0, instances = 0;
    };
    void draw_batches();
    std::vector<Batch> batches_;
    GLuint program_ = 0, ubo_[2] = {0, 0};
    GLuint static_program_ = 0, static_vao_ = 0, static_vbo_ = 0;
    GLsizei static_vertices_ = 0;
    uint64_t instance_count_ = 0, triangles_ = 0;
};

} // namespace shapes::player
