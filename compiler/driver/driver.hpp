// The compiler driver: the pass pipeline as one straight list (load -> lex ->
// parse -> lower -> plan -> emit), with a dump point after each pass, and the
// per-target output. The command line (main.cpp) and the tests both call it.
#pragma once

#include "back/backends.hpp"
#include "front/frontend.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace shapes::driver {

enum class Target { Glsl, Hlsl, Spirv, Cpp, CppInterval, Ir };
enum class SpirvSource { Glsl, Hlsl };

struct Request {
    std::string input;
    Target target = Target::Glsl;
    back::Stage stage = back::Stage::Vertex;
    SpirvSource spirv_from = SpirvSource::Glsl;
    bool spirv_optimize = true;
    std::string module; // C++ namespace; default from the file name
    front::Options front;
    std::vector<std::string> dumps; // tokens, ast, lower, deriv
};

struct SpirvSizes {
    size_t before = 0, after = 0; // bytes
};

struct Result {
    bool ok = false;
    std::string diagnostics;     // rendered errors
    std::string dump_text;       // everything --dump asked for, in pass order
    std::string text;            // textual targets
    std::vector<uint8_t> binary; // spirv
    SpirvSizes spirv;
    int kernel_lines = 0;
    int newton_lines = 0; // back::Emitted::newton_lines (C++ point code)
    ir::NodeCounts counts;
    size_t patches = 0, pairs = 0;
    // C++ targets, per patch: the patch whose emitted code its kernels run
    // (the first of its template's members, or of the patches sharing its
    // kernels; itself otherwise), and the kernel lines emitted under it.
    std::vector<int> code_group, code_lines;
};

// Parses a target name ("glsl", "cpp-interval", ...).
std::optional<Target> parse_target(const std::string& name);
const char* target_name(Target t);
// The file extension a target's output conventionally gets.
std::string target_extension(Target t, back::Stage stage);

Result compile(const Request& request);

// The lowered scene alone (passes 1-3), for commands that need the patches
// themselves (`shapesc render`): false with the rendered errors.
bool load_scene(const Request& request, ir::Scene& scene, std::string& diagnostics);

// For an already compiled scene: every dump pass name the driver knows.
const std::vector<std::string>& dump_passes();

} // namespace shapes::driver
