// Needs analysis and the IR dumps. See plan.hpp.
#include "plan.hpp"

#include "derivative.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <map>
#include <set>
#include <sstream>

namespace shapes::ir {

std::vector<int> patches_under(const Scene& scene, int csg) {
    std::vector<int> out;
    std::vector<int> stack{csg};
    while (!stack.empty()) {
        int c = stack.back();
        stack.pop_back();
        const CsgNode& n = scene.csg[c];
        if (n.op == CsgOp::Leaf) {
            const Solid& s = scene.solids[n.solid];
            out.insert(out.end(), s.patches.begin(), s.patches.end());
        } else {
            stack.push_back(n.right); // left is popped first: left-to-right order
            stack.push_back(n.left);
        }
    }
    return out;
}

namespace {

Vec3 cross(Graph& g, const Vec3& a, const Vec3& b) {
    return {g.sub(g.mul(a[1], b[2]), g.mul(a[2], b[1])),
            g.sub(g.mul(a[2], b[0]), g.mul(a[0], b[2])),
            g.sub(g.mul(a[0], b[1]), g.mul(a[1], b[0]))};
}

Vec3 diff(Differentiator& d, const Vec3& v) {
    return {d.d(v[0]), d.d(v[1]), d.d(v[2])};
}

void collect_pairs(const Scene& scene, Plan& plan) {
    std::set<std::pair<int, int>> seen;
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        std::vector<int> stack{scene.objects[o].root};
        while (!stack.empty()) {
            int c = stack.back();
            stack.pop_back();
            const CsgNode& n = scene.csg[c];
            if (n.op == CsgOp::Leaf) continue;
            for (int a : patches_under(scene, n.left))
                for (int b : patches_under(scene, n.right))
                    if (a != b && seen.insert({a, b}).second)
                        plan.pairs.push_back({static_cast<int>(o), c, a, b});
            stack.push_back(n.right);
            stack.push_back(n.left);
        }
    }
}

} // namespace

std::vector<NodeId> kernel_outputs(const Scene& scene, const PatchPlan& pp) {
    std::vector<NodeId> out;
    for (const Vec3* v : {&pp.position, &pp.du, &pp.dv, &pp.normal})
        out.insert(out.end(), v->begin(), v->end());
    if (pp.second)
        for (const Vec3* v : {&pp.duu, &pp.duv, &pp.dvv})
            out.insert(out.end(), v->begin(), v->end());
    for (const Attribute& a : scene.patches[pp.patch].attributes)
        out.insert(out.end(), a.comps.begin(), a.comps.begin() + a.width);
    return out;
}

namespace {

// A canonical text of the DAG under `roots` with every Const replaced by its
// slot (first-visit order), and the Const nodes in slot order. Equal texts
// mean equal structure, sharing included.
std::string structure(const Graph& g, const std::vector<NodeId>& roots,
                      std::vector<NodeId>& consts) {
    std::map<NodeId, int> number;
    std::map<NodeId, int> const_slot;
    std::string text;
    // Iterative post-order, so deep graphs cannot overflow the stack.
    std::vector<std::pair<NodeId, bool>> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, false});
    std::vector<NodeId> order;
    while (!stack.empty()) {
        auto [n, expanded] = stack.back();
        stack.pop_back();
        if (number.count(n)) continue;
        const Node& node = g.node(n);
        if (!expanded) {
            stack.push_back({n, true});
            if (node.b != kNoNode && !number.count(node.b)) stack.push_back({node.b, false});
            if (node.a != kNoNode && !number.count(node.a)) stack.push_back({node.a, false});
            continue;
        }
        int id = static_cast<int>(number.size());
        number[n] = id;
        text += op_info(node.op).name;
        if (node.op == Op::Const) {
            auto [it, fresh] = const_slot.emplace(n, static_cast<int>(consts.size()));
            if (fresh) consts.push_back(n);
            text += "#" + std::to_string(it->second);
        }
        if (node.op == Op::Var || node.op == Op::Powi) text += "k" + std::to_string(node.k);
        if (node.a != kNoNode) text += " " + std::to_string(number[node.a]);
        if (node.b != kNoNode) text += " " + std::to_string(number[node.b]);
        text += ";";
    }
    for (NodeId r : roots) text += "=" + std::to_string(number[r]);
    return text;
}

void group_templates(const Scene& scene, Plan& plan) {
    std::map<std::string, int> by_structure;
    std::vector<std::vector<NodeId>> consts_of(plan.patches.size());
    for (PatchPlan& pp : plan.patches) {
        if (pp.kernel != pp.patch) continue;
        const Patch& patch = scene.patches[pp.patch];
        std::string key = structure(scene.graph, kernel_outputs(scene, pp), consts_of[pp.patch]);
        key += pp.second ? "|d2" : "|d1";
        for (const Attribute& a : patch.attributes) key += "|" + a.name + std::to_string(a.width);
        auto [it, fresh] = by_structure.emplace(key, static_cast<int>(plan.templates.size()));
        if (fresh) plan.templates.push_back({});
        plan.templates[it->second].members.push_back(pp.patch);
    }
    // Keep groups of two or more; their parameters are the slots whose values differ.
    std::vector<KernelTemplate> kept;
    for (KernelTemplate& t : plan.templates) {
        if (t.members.size() < 2) continue;
        const std::vector<NodeId>& first = consts_of[t.members[0]];
        std::vector<size_t> varying;
        for (size_t j = 0; j < first.size(); ++j)
            for (int m : t.members)
                if (std::bit_cast<uint64_t>(scene.graph.const_value(consts_of[m][j])) !=
                    std::bit_cast<uint64_t>(scene.graph.const_value(first[j]))) {
                    varying.push_back(j);
                    break;
                }
        for (size_t j : varying) t.params.push_back(first[j]);
        for (int m : t.members) {
            std::vector<double> vals;
            for (size_t j : varying) vals.push_back(scene.graph.const_value(consts_of[m][j]));
            t.values.push_back(vals);
        }
        kept.push_back(t);
    }
    plan.templates = kept;
    for (size_t ti = 0; ti < plan.templates.size(); ++ti)
        for (size_t m = 0; m < plan.templates[ti].members.size(); ++m) {
            PatchPlan& pp = plan.patches[plan.templates[ti].members[m]];
            pp.tmpl = static_cast<int>(ti);
            pp.slot = static_cast<int>(m);
        }
    // Patches sharing a kernel share its template too.
    for (PatchPlan& pp : plan.patches)
        if (pp.kernel != pp.patch) {
            pp.tmpl = plan.patches[pp.kernel].tmpl;
            pp.slot = plan.patches[pp.kernel].slot;
        }
}

} // namespace

Plan make_plan(Scene& scene) {
    Plan plan;
    Graph& g = scene.graph;
    collect_pairs(scene, plan);
    std::vector<char> in_pair(scene.patches.size(), 0);
    for (const CsgPair& p : plan.pairs) in_pair[p.a] = in_pair[p.b] = 1;

    // Group patches with equal kernels; a group needs second derivatives when
    // any member is in a pair.
    std::map<std::string, int> first_with;
    std::vector<int> kernel_of(scene.patches.size());
    std::vector<char> group_second(scene.patches.size(), 0);
    for (size_t i = 0; i < scene.patches.size(); ++i) {
        const Patch& patch = scene.patches[i];
        std::string key = std::to_string(patch.position[0]) + "," +
                          std::to_string(patch.position[1]) + "," +
                          std::to_string(patch.position[2]) + (patch.flip ? "f" : "");
        for (const Attribute& a : patch.attributes) {
            key += ";" + a.name + "=";
            for (int k = 0; k < a.width; ++k) key += std::to_string(a.comps[k]) + ",";
        }
        auto [it, fresh] = first_with.emplace(key, static_cast<int>(i));
        kernel_of[i] = it->second;
        if (in_pair[i]) group_second[it->second] = 1;
    }

    // One differentiator per variable for the whole scene: memos are shared,
    // so patches that share subexpressions share their derivatives too.
    Differentiator du(g, 0), dv(g, 1);
    std::vector<NodeId> f_roots, first_roots, second_roots;
    for (size_t i = 0; i < scene.patches.size(); ++i) {
        const Patch& patch = scene.patches[i];
        PatchPlan pp;
        pp.patch = static_cast<int>(i);
        pp.kernel = kernel_of[i];
        pp.in_pair = in_pair[i] != 0;
        if (pp.kernel != pp.patch) {
            // Same nodes as the kernel's patch (interned), no new roots to count.
            PatchPlan copy = plan.patches[pp.kernel];
            copy.patch = pp.patch;
            copy.in_pair = pp.in_pair;
            plan.patches.push_back(copy);
            continue;
        }
        pp.position = patch.position;
        pp.du = diff(du, patch.position);
        pp.dv = diff(dv, patch.position);
        Vec3 n = cross(g, pp.du, pp.dv);
        NodeId len =
            g.unary(Op::Sqrt, g.add(g.add(g.powi(n[0], 2), g.powi(n[1], 2)), g.powi(n[2], 2)));
        for (int k = 0; k < 3; ++k) {
            pp.normal[k] = g.div(n[k], len);
            if (patch.flip) pp.normal[k] = g.neg(pp.normal[k]);
        }
        if (group_second[i]) {
            pp.second = true;
            pp.duu = diff(du, pp.du);
            pp.duv = diff(dv, pp.du);
            pp.dvv = diff(dv, pp.dv);
        }
        for (int k = 0; k < 3; ++k) {
            f_roots.push_back(pp.position[k]);
            first_roots.push_back(pp.du[k]);
            first_roots.push_back(pp.dv[k]);
            if (pp.second) {
                second_roots.push_back(pp.duu[k]);
                second_roots.push_back(pp.duv[k]);
                second_roots.push_back(pp.dvv[k]);
            }
        }
        for (const Attribute& a : patch.attributes)
            if (std::find(plan.attributes.begin(), plan.attributes.end(), a.name) ==
                plan.attributes.end())
                plan.attributes.push_back(a.name);
        plan.patches.push_back(pp);
    }
    group_templates(scene, plan);
    std::vector<NodeId> all_first = f_roots;
    all_first.insert(all_first.end(), first_roots.begin(), first_roots.end());
    plan.counts.f = dag_size(g, f_roots);
    plan.counts.first = dag_size(g, all_first);
    plan.counts.tree_first = tree_size(g, first_roots);
    if (!second_roots.empty()) {
        std::vector<NodeId> all = all_first;
        all.insert(all.end(), second_roots.begin(), second_roots.end());
        plan.counts.second = dag_size(g, all);
        plan.counts.tree_second = tree_size(g, second_roots);
    }
    return plan;
}

namespace {

std::string number(double v) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

void dump_nodes(std::ostringstream& os, const Graph& g, const std::vector<NodeId>& roots) {
    std::vector<char> mask = reachable(g, roots);
    for (size_t i = 0; i < g.size(); ++i) {
        if (!mask[i]) continue;
        const Node& n = g.node(static_cast<NodeId>(i));
        os << "  %" << i << " = " << op_info(n.op).text;
        if (n.op == Op::Const) os << " " << number(n.value);
        if (n.op == Op::Var || n.op == Op::Powi) os << " " << n.k;
        if (n.a != kNoNode) os << " %" << n.a;
        if (n.b != kNoNode) os << " %" << n.b;
        os << "\n";
    }
}

void dump_vec(std::ostringstream& os, const char* what, const Vec3& v) {
    os << "    " << what << " = (%" << v[0] << ", %" << v[1] << ", %" << v[2] << ")\n";
}

const char* csg_name(CsgOp op) {
    switch (op) {
    case CsgOp::Leaf:
        return "solid";
    case CsgOp::Union:
        return "union";
    case CsgOp::Intersection:
        return "intersection";
    case CsgOp::Difference:
        return "difference";
    }
    return "?";
}

} // namespace

std::string dump_scene(const Scene& scene) {
    std::ostringstream os;
    std::vector<NodeId> roots;
    for (const Patch& p : scene.patches) {
        roots.insert(roots.end(), p.position.begin(), p.position.end());
        for (const Attribute& a : p.attributes)
            for (int k = 0; k < a.width; ++k) roots.push_back(a.comps[k]);
    }
    os << "graph (" << dag_size(scene.graph, roots) << " nodes reached of " << scene.graph.size()
       << ")\n";
    dump_nodes(os, scene.graph, roots);
    for (const Patch& p : scene.patches) {
        os << "patch " << p.name << " (" << p.u.name << " in [" << number(p.u.lo) << ", "
           << number(p.u.hi) << "]" << (p.u.periodic ? " periodic" : "") << ", " << p.v.name
           << " in [" << number(p.v.lo) << ", " << number(p.v.hi) << "]"
           << (p.v.periodic ? " periodic" : "") << ")" << (p.flip ? " flipped" : "") << "\n";
        dump_vec(os, "position", p.position);
        for (const Attribute& a : p.attributes) {
            os << "    " << a.name << " = (";
            for (int k = 0; k < a.width; ++k) os << (k ? ", %" : "%") << a.comps[k];
            os << ")\n";
        }
    }
    for (size_t i = 0; i < scene.solids.size(); ++i) {
        os << "solid " << i << " = {";
        for (size_t k = 0; k < scene.solids[i].patches.size(); ++k)
            os << (k ? ", " : "") << scene.patches[scene.solids[i].patches[k]].name;
        os << "}\n";
    }
    for (size_t i = 0; i < scene.csg.size(); ++i) {
        const CsgNode& c = scene.csg[i];
        os << "csg " << i << " = " << csg_name(c.op);
        if (c.op == CsgOp::Leaf)
            os << " " << c.solid;
        else
            os << "(" << c.left << ", " << c.right << ")";
        os << "\n";
    }
    for (const Object& o : scene.objects) os << "object " << o.name << " = csg " << o.root << "\n";
    return os.str();
}

std::string dump_plan(const Scene& scene, const Plan& plan) {
    std::ostringstream os;
    std::vector<NodeId> roots;
    for (const PatchPlan& p : plan.patches) {
        for (const Vec3* v : {&p.position, &p.du, &p.dv, &p.normal})
            roots.insert(roots.end(), v->begin(), v->end());
        if (p.second)
            for (const Vec3* v : {&p.duu, &p.duv, &p.dvv})
                roots.insert(roots.end(), v->begin(), v->end());
    }
    os << "derivatives (" << dag_size(scene.graph, roots) << " nodes)\n";
    dump_nodes(os, scene.graph, roots);
    for (const PatchPlan& p : plan.patches) {
        if (p.kernel != p.patch) {
            os << "patch " << scene.patches[p.patch].name << " uses the kernels of "
               << scene.patches[p.kernel].name << "\n";
            continue;
        }
        os << "patch " << scene.patches[p.patch].name << "\n";
        dump_vec(os, "P", p.position);
        dump_vec(os, "dP/du", p.du);
        dump_vec(os, "dP/dv", p.dv);
        dump_vec(os, "N", p.normal);
        if (p.second) {
            dump_vec(os, "d2P/du2", p.duu);
            dump_vec(os, "d2P/dudv", p.duv);
            dump_vec(os, "d2P/dv2", p.dvv);
        }
    }
    for (const CsgPair& pr : plan.pairs)
        os << "pair " << scene.patches[pr.a].name << " x " << scene.patches[pr.b].name << " (csg "
           << pr.csg << " of object " << scene.objects[pr.object].name << ")\n";
    os << "counts f=" << plan.counts.f << " f+d1=" << plan.counts.first
       << " f+d1+d2=" << plan.counts.second << " tree(d1)=" << number(plan.counts.tree_first)
       << " tree(d2)=" << number(plan.counts.tree_second) << "\n";
    return os.str();
}

} // namespace shapes::ir
