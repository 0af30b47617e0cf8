// The sampling triangles of one CSG object for `shapesc render` and `view`
// (lang-spec/render.md, "CSG objects"): the object is baked (or its .shobj
// given), the trimmed domains are read from the .shobj, the curve points of
// every span are computed once by the run time's Newton evaluator (with the
// patches' IR evaluated in double as the kernel), and every patch is cut by
// runtime/tess: dropped patches not at all, whole ones by the edge rule,
// trimmed ones around their curve triangles' fans.
#pragma once

#include "driver.hpp"
#include "shapes/player.hpp"

#include <string>
#include <vector>

namespace shapes::driver {

struct CsgDrawRequest {
    Request model;
    std::string object; // its name in the model
    std::string shobj;  // a baked object to use (empty: bake it now)
    double edge = 0.25; // parametric edge length
    int n = 4;          // instance mesh segments per edge
};

struct CsgDrawSummary {
    size_t patches = 0, whole = 0, trimmed = 0, dropped = 0;
    size_t static_triangles = 0; // trimmed patches' static triangles, and 2 per whole patch
    size_t spans = 0;
    uint64_t curve_points = 0; // evaluated by Newton for this density (span ends excluded)
    double curve_seconds = 0;  // their evaluation
    double subdivide_seconds = 0;
    uint64_t newton_failures = 0;
    std::vector<int> drawn; // the patches not dropped
};

// Appends the object's instances to ds.trimmed_nnn and ds.trimmed_nn1.
// False with a message (a bake that failed, a stale .shobj, a point that did
// not converge).
bool csg_instances(const CsgDrawRequest& request, player::DrawScene& ds, CsgDrawSummary& summary,
                   std::string& error);

} // namespace shapes::driver
