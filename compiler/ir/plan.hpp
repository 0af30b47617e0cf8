// The needs analysis: decides, before any backend runs, which nodes every
// target emits for a scene. Each patch gets its position, first derivatives
// and normal; second derivatives only when the patch takes part in a CSG
// operation (the bake bounds the Jacobian's Lipschitz constant with them).
// Patches whose expressions are identical share one set of kernels.
// CSG pairs are every (patch of left operand, patch of right operand) of every
// CSG node of every object, deduplicated. A scene without CSG has no pairs, so
// no backend emits Jacobian or interval code for it.
#pragma once

#include "scene.hpp"

#include <array>
#include <string>
#include <vector>

namespace shapes::ir {

using Vec3 = std::array<NodeId, 3>;

struct PatchPlan {
    int patch = -1;
    // Patches with the same position and attribute nodes and orientation have
    // the same kernels (hash-consing makes equal expressions equal handles):
    // `kernel` is the first such patch, whose kernels every backend emits once
    // and all of them call. Domains stay per patch.
    int kernel = -1;
    bool in_pair = false; // this patch takes part in a CSG pair
    int tmpl = -1;        // index into Plan::templates, or -1 (kernel is emitted as is)
    int slot = -1;        // this kernel's member index in its template
    Vec3 position{};
    Vec3 du{}, dv{};          // dP/du, dP/dv
    Vec3 normal{};            // normalize(du x dv), negated when the patch is flipped
    bool second = false;      // second derivatives wanted (patch is in a CSG pair)
    Vec3 duu{}, duv{}, dvv{}; // valid when `second`
};

struct CsgPair {
    int object = -1;
    int csg = -1;       // the CsgNode whose operation meets the two patches
    int a = -1, b = -1; // patch indices: a from the left operand, b from the right
};

struct NodeCounts {
    size_t f = 0;           // DAG nodes of the positions
    size_t first = 0;       // DAG nodes of positions + first derivatives (shared)
    size_t second = 0;      // ... + second derivatives (0 when none are emitted)
    double tree_first = 0;  // the first derivatives as unshared trees
    double tree_second = 0; // the second derivatives as unshared trees
};

// Kernels that differ only in the values of some constants (a bolt rotated
// by 72 and by 144 degrees) share one template: the backends emit its code
// once, over parameters k[0..n), and each member passes its own values.
// Structure is compared on the whole DAG of everything a kernel emits, with
// sharing, so a member is never given code that computes something else.
struct KernelTemplate {
    std::vector<int> members;   // kernel patches (PatchPlan::kernel == patch), first is emitted
    std::vector<NodeId> params; // the first member's Const nodes that vary, in slot order
    std::vector<std::vector<double>> values; // values[m][j]: member m's value of param j
};

// The outputs a kernel emits, in a fixed order (what the template compares).
std::vector<NodeId> kernel_outputs(const Scene& scene, const PatchPlan& pp);

struct Plan {
    std::vector<PatchPlan> patches;        // one per Scene::patches entry, same order
    std::vector<KernelTemplate> templates; // only groups of two or more kernels
    std::vector<CsgPair> pairs;
    std::vector<std::string> attributes; // union of attribute names, first-seen order
    NodeCounts counts;
};

// Builds the plan; adds derivative nodes to scene.graph.
Plan make_plan(Scene& scene);

// The patches under a CSG node (all leaves of its subtree), in order.
std::vector<int> patches_under(const Scene& scene, int csg);

// Printable dump of the plan (derivative nodes by handle), for --dump=deriv.
std::string dump_plan(const Scene& scene, const Plan& plan);
// Printable dump of the graph and scene, for --dump=lower and --target ir.
std::string dump_scene(const Scene& scene);

} // namespace shapes::ir
