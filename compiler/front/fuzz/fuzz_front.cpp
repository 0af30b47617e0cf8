// libFuzzer entry point for the front end. Each input is one program; an
// optional first line `-D name=value` becomes a -D override. Imports read
// only the stdlib (file imports are off), and the resource limits are small
// so that every input finishes quickly. Besides the sanitizers, the scene of
// a successful compile is checked against the invariants of ir/scene.hpp,
// and a failed compile must have reported an error.
#include "front/frontend.hpp"

#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <string_view>

using namespace shapes;

namespace {

void check(bool ok) {
    if (!ok) __builtin_trap();
}

void check_scene(const ir::Scene& s) {
    const auto n = static_cast<ir::NodeId>(s.graph.size());
    std::set<std::string> names;
    for (const ir::Patch& p : s.patches) {
        check(names.insert(p.name).second);
        check(p.u.lo < p.u.hi && p.v.lo < p.v.hi);
        for (ir::NodeId id : p.position) check(id >= 0 && id < n);
        for (const ir::Attribute& a : p.attributes) {
            check(a.width >= 1 && a.width <= 3);
            for (int k = 0; k < 3; ++k)
                check(k < a.width ? a.comps[k] >= 0 && a.comps[k] < n : a.comps[k] == ir::kNoNode);
        }
    }
    for (ir::NodeId id = 0; id < n; ++id) {
        const ir::Node& node = s.graph.node(id);
        check(node.a < id && node.b < id);
        if (node.op == ir::Op::Var) check(node.k == 0 || node.k == 1);
    }
    for (const ir::Solid& solid : s.solids) {
        check(!solid.patches.empty());
        for (int p : solid.patches) check(p >= 0 && p < static_cast<int>(s.patches.size()));
    }
    for (size_t i = 0; i < s.csg.size(); ++i) {
        const ir::CsgNode& c = s.csg[i];
        if (c.op == ir::CsgOp::Leaf) {
            check(c.solid >= 0 && c.solid < static_cast<int>(s.solids.size()));
        } else {
            check(c.left >= 0 && c.left < static_cast<int>(i));
            check(c.right >= 0 && c.right < static_cast<int>(i));
        }
    }
    for (const ir::Object& o : s.objects)
        check(o.root >= 0 && o.root < static_cast<int>(s.csg.size()));
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string_view text(reinterpret_cast<const char*>(data), size);
    front::Options options;
    options.stdlib_dir = SHAPES_STDLIB_DIR;
    options.allow_file_imports = false;
    options.max_call_depth = 64;
    options.max_steps = 200'000;
    options.max_nodes = 100'000;
    options.max_eval_depth = 1'000;
    if (text.substr(0, 3) == "-D ") {
        size_t end = text.find('\n');
        std::string_view line =
            text.substr(3, end == std::string_view::npos ? text.size() : end - 3);
        size_t eq = line.find('=');
        if (eq != std::string_view::npos)
            options.defines.emplace_back(std::string(line.substr(0, eq)),
                                         std::string(line.substr(eq + 1)));
        text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    }
    ir::Scene scene;
    front::Diagnostics diags;
    bool ok = front::compile_source("fuzz.shape", text, options, scene, diags);
    check(ok != diags.has_errors());
    if (ok) check_scene(scene);
    (void)diags.render();
    (void)front::dump_tokens("fuzz.shape", text);
    (void)front::dump_ast("fuzz.shape", text);
    return 0;
}
