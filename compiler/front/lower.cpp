// Lowering of object values into the scene; see lower.hpp for the invariants.
#include "lower.hpp"

#include <map>

namespace shapes::front {

namespace {

class Lowerer {
  public:
    Lowerer(const std::string& object, ir::Scene& scene) : object_(object), scene_(scene) {}

    int patch(const PatchPtr& p) {
        if (auto it = patches_.find(p.get()); it != patches_.end()) return it->second;
        ir::Patch out;
        out.name = object_ + "_" + std::to_string(next_patch_++);
        out.u = p->u;
        out.v = p->v;
        out.position = p->position;
        out.attributes = p->attributes;
        out.flip = p->flip;
        out.loc = p->loc;
        scene_.patches.push_back(std::move(out));
        int index = static_cast<int>(scene_.patches.size()) - 1;
        patches_[p.get()] = index;
        return index;
    }

    int solid(const SolidPtr& s) {
        if (auto it = solids_.find(s.get()); it != solids_.end()) return it->second;
        ir::Solid out;
        out.loc = s->loc;
        for (const PatchPtr& p : s->patches) out.patches.push_back(patch(p));
        scene_.solids.push_back(std::move(out));
        int index = static_cast<int>(scene_.solids.size()) - 1;
        solids_[s.get()] = index;
        return index;
    }

    int csg(const CsgPtr& n) {
        if (auto it = csgs_.find(n.get()); it != csgs_.end()) return it->second;
        ir::CsgNode out;
        out.op = n->op;
        out.loc = n->loc;
        if (n->op == ir::CsgOp::Leaf) {
            out.solid = solid(n->solid);
        } else {
            out.left = csg(n->left);
            out.right = csg(n->right);
        }
        scene_.csg.push_back(std::move(out));
        int index = static_cast<int>(scene_.csg.size()) - 1;
        csgs_[n.get()] = index;
        return index;
    }

  private:
    const std::string& object_;
    ir::Scene& scene_;
    int next_patch_ = 0;
    std::map<const PatchVal*, int> patches_;
    std::map<const SolidVal*, int> solids_;
    std::map<const CsgVal*, int> csgs_;
};

} // namespace

int lower_object(const std::string& name, const Value& value, const ir::SourceLoc& loc,
                 ir::Scene& scene) {
    Lowerer l(name, scene);
    ir::Object obj;
    obj.name = name;
    obj.loc = loc;
    if (value.type == Type::Solid) {
        ir::CsgNode leaf;
        leaf.op = ir::CsgOp::Leaf;
        leaf.solid = l.solid(value.solid());
        leaf.loc = value.solid()->loc;
        scene.csg.push_back(std::move(leaf));
        obj.root = static_cast<int>(scene.csg.size()) - 1;
    } else {
        obj.root = l.csg(value.csg());
    }
    scene.objects.push_back(std::move(obj));
    return static_cast<int>(scene.objects.size()) - 1;
}

} // namespace shapes::front
