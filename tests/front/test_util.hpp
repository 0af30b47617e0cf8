// Helpers shared by the front-end tests: compile a string, evaluate a patch.
#pragma once

#include "front/frontend.hpp"

#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

namespace shapes::front::test {

struct Compiled {
    ir::Scene scene;
    Diagnostics diags;
    bool ok = false;
    std::vector<std::string> codes() const { return diags.codes(); }
};

// Compiles `text` as the file `name` (imports resolve against its folder).
inline void compile(Compiled& c, const std::string& text, Options options = {},
                    const std::string& name = "test.shape") {
    c.ok = compile_source(name, text, options, c.scene, c.diags);
}

// The position of patch `p` at (u, v), by interpreting the graph.
inline std::array<double, 3> eval_position(const ir::Scene& s, const ir::Patch& p, double u,
                                           double v) {
    ir::NodeId top = std::max({p.position[0], p.position[1], p.position[2]});
    std::vector<double> values = ir::evaluate(s.graph, {u, v}, top);
    return {values[p.position[0]], values[p.position[1]], values[p.position[2]]};
}

inline double eval_node(const ir::Scene& s, ir::NodeId n, double u, double v) {
    return ir::evaluate(s.graph, {u, v}, n)[n];
}

} // namespace shapes::front::test
