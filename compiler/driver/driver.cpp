// The pass pipeline. See driver.hpp.
#include "driver.hpp"

#include "back/spirv/spirv.hpp"
#include "ir/plan.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace shapes::driver {

namespace {

bool wants(const Request& r, const char* pass) {
    return std::find(r.dumps.begin(), r.dumps.end(), pass) != r.dumps.end();
}

bool read_file(const std::string& path, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    return true;
}

} // namespace

const std::vector<std::string>& dump_passes() {
    static const std::vector<std::string> passes{"tokens", "ast", "lower", "deriv"};
    return passes;
}

std::optional<Target> parse_target(const std::string& name) {
    if (name == "glsl") return Target::Glsl;
    if (name == "hlsl") return Target::Hlsl;
    if (name == "spirv") return Target::Spirv;
    if (name == "cpp") return Target::Cpp;
    if (name == "cpp-interval") return Target::CppInterval;
    if (name == "ir") return Target::Ir;
    return std::nullopt;
}

const char* target_name(Target t) {
    switch (t) {
    case Target::Glsl:
        return "glsl";
    case Target::Hlsl:
        return "hlsl";
    case Target::Spirv:
        return "spirv";
    case Target::Cpp:
        return "cpp";
    case Target::CppInterval:
        return "cpp-interval";
    case Target::Ir:
        return "ir";
    }
    return "?";
}

std::string target_extension(Target t, back::Stage stage) {
    const bool vert = stage == back::Stage::Vertex;
    switch (t) {
    case Target::Glsl:
        return vert ? ".vert" : ".frag";
    case Target::Hlsl:
        return vert ? ".vs.hlsl" : ".ps.hlsl";
    case Target::Spirv:
        return vert ? ".vert.spv" : ".frag.spv";
    case Target::Cpp:
        return ".hpp";
    case Target::CppInterval:
        return ".interval.hpp";
    case Target::Ir:
        return ".ir";
    }
    return "";
}

bool load_scene(const Request& rq, ir::Scene& scene, std::string& diagnostics) {
    std::string source;
    if (!read_file(rq.input, source)) {
        diagnostics = rq.input + ": error[E0310]: cannot read '" + rq.input +
                      "': " + std::strerror(errno) + "\n";
        return false;
    }
    front::Diagnostics diags;
    if (!front::compile_source(rq.input, source, rq.front, scene, diags)) {
        diagnostics = diags.render();
        return false;
    }
    return true;
}

Result compile(const Request& rq) {
    Result res;
    std::string source;
    if (!read_file(rq.input, source)) {
        res.diagnostics = rq.input + ": error[E0310]: cannot read '" + rq.input +
                          "': " + std::strerror(errno) + "\n";
        return res;
    }
    std::ostringstream dump;
    // Pass 1-2: lexing and parsing (dumped here; compile_source runs them again).
    if (wants(rq, "tokens")) dump << front::dump_tokens(rq.input, source);
    if (wants(rq, "ast")) dump << front::dump_ast(rq.input, source);
    // Pass 3: names, types, evaluation into the expression graph.
    ir::Scene scene;
    front::Diagnostics diags;
    if (!front::compile_source(rq.input, source, rq.front, scene, diags)) {
        res.diagnostics = diags.render();
        res.dump_text = dump.str();
        return res;
    }
    if (wants(rq, "lower")) dump << ir::dump_scene(scene);
    // Pass 4: needs analysis and derivatives.
    ir::Plan plan = ir::make_plan(scene);
    if (wants(rq, "deriv")) dump << ir::dump_plan(scene, plan);
    res.counts = plan.counts;
    res.patches = scene.patches.size();
    res.pairs = plan.pairs.size();
    res.dump_text = dump.str();

    // Pass 5: emission.
    std::string module = rq.module;
    if (module.empty()) module = std::filesystem::path(rq.input).stem().string();
    back::EmitContext cx{scene, plan, std::filesystem::path(rq.input).filename().string(),
                         back::cpp_identifier(module), SHAPES_VERSION};
    back::Emitted out;
    switch (rq.target) {
    case Target::Glsl:
        out = back::emit_glsl(cx, rq.stage);
        break;
    case Target::Hlsl:
        out = back::emit_hlsl(cx, rq.stage);
        break;
    case Target::Cpp:
        out = back::emit_cpp(cx);
        break;
    case Target::CppInterval:
        out = back::emit_cpp_interval(cx);
        break;
    case Target::Ir:
        out.text = ir::dump_scene(scene) + ir::dump_plan(scene, plan);
        break;
    case Target::Spirv: {
        const bool hlsl = rq.spirv_from == SpirvSource::Hlsl;
        back::Emitted src = hlsl ? back::emit_hlsl(cx, rq.stage) : back::emit_glsl(cx, rq.stage);
        out.kernel_lines = src.kernel_lines;
        spirv::Module m = spirv::compile(
            src.text, hlsl ? spirv::Language::Hlsl : spirv::Language::Glsl,
            rq.stage == back::Stage::Vertex ? spirv::Stage::Vertex : spirv::Stage::Fragment);
        if (!m.ok) {
            res.diagnostics = rq.input + ": error[E0601]: internal error: generated " +
                              (hlsl ? "HLSL" : "GLSL") + " did not compile with glslang:\n" + m.log;
            return res;
        }
        res.spirv.before = m.words.size() * 4;
        if (std::string v = spirv::validate(m.words); !v.empty()) {
            res.diagnostics = rq.input + ": error[E0602]: internal error: SPIR-V invalid:\n" + v;
            return res;
        }
        if (rq.spirv_optimize) {
            spirv::Module o = spirv::optimize_size(m.words);
            if (!o.ok) {
                res.diagnostics =
                    rq.input + ": error[E0603]: internal error: SPIR-V optimiser failed:\n" + o.log;
                return res;
            }
            m = o;
        }
        res.spirv.after = m.words.size() * 4;
        res.binary = spirv::to_bytes(m.words);
        break;
    }
    }
    res.text = out.text;
    res.kernel_lines = out.kernel_lines;
    res.newton_lines = out.newton_lines;
    res.code_lines = out.patch_lines;
    for (const ir::PatchPlan& pp : plan.patches) {
        const ir::PatchPlan& k = plan.patches[size_t(pp.kernel)];
        res.code_group.push_back(k.tmpl >= 0 ? plan.templates[size_t(k.tmpl)].members[0]
                                             : pp.kernel);
    }
    res.ok = true;
    return res;
}

} // namespace shapes::driver
