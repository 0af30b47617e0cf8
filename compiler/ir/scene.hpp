// A lowered scene: what the front end hands to the middle end. Everything in
// it is compile-time resolved: functions are inlined, loops unrolled, params
// substituted. Surfaces are expression-graph nodes over Var 0 (u) and Var 1 (v).
//
// Invariants:
//  - every Patch's position and attribute nodes live in `graph` and depend on
//    at most Var 0 and Var 1;
//  - CsgNode children have smaller indices than their parent;
//  - a Solid's patches together bound a closed region (the front end cannot
//    prove this; the bake checks it).
#pragma once

#include "graph.hpp"

#include <array>
#include <string>
#include <vector>

namespace shapes::ir {

struct SourceLoc {
    std::string file;
    int line = 0;
    int col = 0;
};

struct ParamDomain {
    std::string name; // the parameter's name in the source, e.g. "u"
    double lo = 0.0;
    double hi = 1.0;
    bool periodic = false; // lo and hi are glued (a full revolution)
};

struct Attribute {
    std::string name;              // e.g. "uv", "color"
    int width = 1;                 // 1, 2 or 3 components
    std::array<NodeId, 3> comps{}; // unused components are kNoNode
};

struct Patch {
    std::string name; // unique, a C identifier, e.g. "hub_p3"
    ParamDomain u, v;
    std::array<NodeId, 3> position{};
    std::vector<Attribute> attributes;
    bool flip = false; // outward normal is -(dP/du x dP/dv)
    SourceLoc loc;
};

struct Solid {
    std::vector<int> patches; // indices into Scene::patches
    SourceLoc loc;
};

enum class CsgOp { Leaf, Union, Intersection, Difference };

struct CsgNode {
    CsgOp op = CsgOp::Leaf;
    int solid = -1;            // Leaf: index into Scene::solids
    int left = -1, right = -1; // others: indices into Scene::csg
    SourceLoc loc;
};

struct Object {
    std::string name;
    int root = -1; // index into Scene::csg
    SourceLoc loc;
};

struct Scene {
    Graph graph;
    std::vector<Patch> patches;
    std::vector<Solid> solids;
    std::vector<CsgNode> csg;
    std::vector<Object> objects;
};

} // namespace shapes::ir
