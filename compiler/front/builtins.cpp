// The intrinsic functions of the prelude (builtins.def), evaluated on the
// graph. Smooth intrinsics accept symbolic floats and check their domain when
// the argument is known (sqrt(-1) is an error here, not a NaN at run time);
// non-smooth ones (abs min max clamp floor) need known arguments (E0402).
// Profiles hold known control points; point() and tangent() evaluate a
// segment in Bernstein form on the graph, so `t` may be symbolic (a
// coordinate whose four control values are equal is that constant). Surfaces and
// CSG builtins build new immutable values; nothing is mutated.
#include "builtins.hpp"

#include "eval.hpp"

#include <charconv>
#include <cmath>
#include <map>

namespace shapes::front {

namespace {

const BuiltinInfo kBuiltins[] = {
#define BUILTIN(id, name, min_args, max_args, params) {name, min_args, max_args, params},
#include "builtins.def"
};

std::string num_text(double v) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string ordinal_arg(const char* fn, size_t i) {
    return "argument " + std::to_string(i + 1) + " of '" + fn + "'";
}

} // namespace

int builtin_count() {
    return static_cast<int>(std::size(kBuiltins));
}
const BuiltinInfo& builtin_info(int id) {
    return kBuiltins[id];
}
int find_builtin(std::string_view name) {
    for (int i = 0; i < builtin_count(); ++i)
        if (name == kBuiltins[i].name) return i;
    return -1;
}

namespace {

// The helpers of one builtin call: argument checks with the right locations.
class Call {
  public:
    Call(Evaluator& ev, int id, std::vector<Value>& args, const std::vector<Loc>& locs, Loc loc)
        : ev(ev), g(ev.graph()), name(builtin_info(id).name), args(args), locs(locs), loc(loc) {}

    Evaluator& ev;
    ir::Graph& g;
    const char* name;
    std::vector<Value>& args;
    const std::vector<Loc>& locs;
    Loc loc;

    std::string what(size_t i) const {
        Signature sig = signature_of_builtin(find_builtin(name));
        if (i < sig.params.size()) return "argument '" + sig.params[i] + "' of '" + name + "'";
        return ordinal_arg(name, i);
    }
    bool is(size_t i, TypeName t) {
        return ev.check_type(args[i], t, locs[i], [&] { return what(i); });
    }
    // A float argument that must be known, because `name` is not smooth.
    bool known_float(size_t i, double& out) {
        if (!is(i, TypeName::Float)) return false;
        if (!ev.known(args[i])) {
            Signature sig = signature_of_builtin(find_builtin(name));
            ev.diags().error(Code::E0402, loc, {name, "its argument '" + sig.params[i] + "'"});
            return false;
        }
        out = ev.number(args[i]);
        return true;
    }
    Value num(double x) { return ev.constant(x); }
    ir::NodeId c(double x) { return g.constant(x); }
    ir::NodeId op(ir::Op o, ir::NodeId a, ir::NodeId b = ir::kNoNode) {
        return ev.op(o, a, b, loc, name);
    }
    // Componentwise sums of products; kNoNode propagates.
    ir::NodeId mul(ir::NodeId a, ir::NodeId b) {
        return a == ir::kNoNode || b == ir::kNoNode ? ir::kNoNode : op(ir::Op::Mul, a, b);
    }
    ir::NodeId add(ir::NodeId a, ir::NodeId b) {
        return a == ir::kNoNode || b == ir::kNoNode ? ir::kNoNode : op(ir::Op::Add, a, b);
    }
    ir::NodeId sub(ir::NodeId a, ir::NodeId b) {
        return a == ir::kNoNode || b == ir::kNoNode ? ir::kNoNode : op(ir::Op::Sub, a, b);
    }
    Value scalar(ir::NodeId n) { return n == ir::kNoNode ? Value::error() : Value::scalar(n); }
    Value vec(int w, std::array<ir::NodeId, 3> comps) {
        for (int i = 0; i < w; ++i)
            if (comps[i] == ir::kNoNode) return Value::error();
        return Value::vec(w, comps);
    }
    bool domain_error(const std::string& call, const char* why) {
        ev.diags().error(Code::E0408, loc, {call, why});
        return false;
    }
};

Value smooth_unary(Call& c, ir::Op op) {
    if (!c.is(0, TypeName::Float)) return Value::error();
    const Value& x = c.args[0];
    if (c.ev.known(x)) {
        double v = c.ev.number(x);
        std::string shown = std::string(c.name) + "(" + num_text(v) + ")";
        if (op == ir::Op::Sqrt && v < 0)
            c.domain_error(shown, "the argument must be >= 0");
        else if (op == ir::Op::Log && v <= 0)
            c.domain_error(shown, "the argument must be > 0");
        else if ((op == ir::Op::Asin || op == ir::Op::Acos) && std::fabs(v) > 1)
            c.domain_error(shown, "the argument must be in [-1, 1]");
        else
            return c.scalar(c.op(op, x.num[0]));
        return Value::error();
    }
    return c.scalar(c.op(op, x.num[0]));
}

Value power(Call& c) {
    if (!c.is(0, TypeName::Float) || !c.is(1, TypeName::Float)) return Value::error();
    const Value& x = c.args[0];
    const Value& n = c.args[1];
    bool x_known = c.ev.known(x);
    double xv = x_known ? c.ev.number(x) : 0.0;
    if (c.ev.known(n)) {
        double nv = c.ev.number(n);
        if (nv == std::floor(nv) && std::fabs(nv) <= 2147483647.0) {
            // A known integer exponent is an exact product, valid for every x.
            if (x_known && xv == 0 && nv < 0) {
                c.domain_error("pow(0, " + num_text(nv) + ")", "zero to a negative power");
                return Value::error();
            }
            ir::NodeId r = c.g.powi(x.num[0], static_cast<int32_t>(nv));
            if (!c.g.is_const(r) && !c.g.depends_on_var(r)) {
                c.ev.diags().error(Code::E0410, c.loc, {c.name});
                return Value::error();
            }
            return Value::scalar(r);
        }
    }
    if (x_known && xv <= 0) {
        c.domain_error("pow(" + num_text(xv) + ", n)",
                       "a power that is not a known whole number needs a base > 0");
        return Value::error();
    }
    return c.scalar(c.op(ir::Op::Pow, x.num[0], n.num[0]));
}

// min/max over one or more known floats.
Value min_max(Call& c, bool is_max) {
    const std::vector<Value>& items = c.args;
    double best = 0;
    for (size_t i = 0; i < items.size(); ++i) {
        const Value& v = items[i];
        Loc at = i < c.locs.size() ? c.locs[i] : c.loc;
        if (!c.ev.check_type(v, TypeName::Float, at, [&] { return ordinal_arg(c.name, i); }))
            return Value::error();
        if (v.is_error()) return v;
        if (!c.ev.known(v)) {
            c.ev.diags().error(Code::E0402, c.loc,
                               {c.name, "its argument " + std::to_string(i + 1)});
            return Value::error();
        }
        double x = c.ev.number(v);
        if (i == 0 || (is_max ? x > best : x < best)) best = x;
    }
    return c.num(best);
}

Value dot(Call& c, const Value& a, const Value& b) {
    ir::NodeId sum = c.mul(a.num[0], b.num[0]);
    for (int i = 1; i < a.width(); ++i) sum = c.add(sum, c.mul(a.num[i], b.num[i]));
    return c.scalar(sum);
}

bool vector_arg(Call& c, size_t i) {
    if (c.args[i].width() >= 2) return true;
    c.ev.diags().error(Code::E0401, c.locs[i],
                       {c.what(i), "vec2 or vec3", type_text(c.args[i].type)});
    return false;
}

// Known vec2 control points from a list, for bezier2 and bspline2.
bool control_points(Call& c, std::vector<std::array<double, 2>>& out) {
    if (!c.is(0, TypeName::List)) return false;
    const ListVal& list = c.args[0].list();
    for (size_t i = 0; i < list.size(); ++i) {
        const Value& p = list[i];
        auto what = [&] { return "control point " + std::to_string(i) + " of '" + c.name + "'"; };
        if (p.is_error() || !c.ev.check_type(p, TypeName::Vec2, c.locs[0], what)) return false;
        if (!c.ev.known(p)) {
            c.ev.diags().error(Code::E0407, c.locs[0], {what()});
            return false;
        }
        out.push_back({c.g.const_value(p.num[0]), c.g.const_value(p.num[1])});
    }
    return true;
}

Value profile_of(std::vector<Bezier> segments) {
    auto p = std::make_shared<ProfileVal>();
    p->segments = std::move(segments);
    return Value::object<ProfileVal>(Type::Profile, p);
}

Value bezier2(Call& c) {
    std::vector<std::array<double, 2>> pts;
    if (!control_points(c, pts)) return Value::error();
    if (pts.size() < 4 || (pts.size() - 1) % 3 != 0) {
        c.ev.diags().error(Code::E0416, c.loc,
                           {"bezier2", "3k+1 (k >= 1)", std::to_string(pts.size())});
        return Value::error();
    }
    std::vector<Bezier> segs;
    for (size_t s = 0; s + 3 < pts.size(); s += 3) {
        Bezier b;
        for (int k = 0; k < 4; ++k) {
            b.x[k] = pts[s + k][0];
            b.y[k] = pts[s + k][1];
        }
        segs.push_back(b);
    }
    return profile_of(std::move(segs));
}

// A uniform cubic B-spline: span i over P[i..i+3] is the Bezier segment
// ((P0+4P1+P2)/6, (2P1+P2)/3, (P1+2P2)/3, (P1+4P2+P3)/6).
Value bspline2(Call& c) {
    std::vector<std::array<double, 2>> pts;
    if (!control_points(c, pts)) return Value::error();
    if (pts.size() < 4) {
        c.ev.diags().error(Code::E0416, c.loc,
                           {"bspline2", "at least 4", std::to_string(pts.size())});
        return Value::error();
    }
    std::vector<Bezier> segs;
    for (size_t s = 0; s + 3 < pts.size(); ++s) {
        Bezier b;
        for (int d = 0; d < 2; ++d) {
            double p0 = pts[s][d], p1 = pts[s + 1][d], p2 = pts[s + 2][d], p3 = pts[s + 3][d];
            std::array<double, 4>& out = d == 0 ? b.x : b.y;
            out = {(p0 + 4 * p1 + p2) / 6, (2 * p1 + p2) / 3, (p1 + 2 * p2) / 3,
                   (p1 + 4 * p2 + p3) / 6};
        }
        for (int k = 0; k < 4; ++k)
            if (!std::isfinite(b.x[k]) || !std::isfinite(b.y[k])) {
                c.ev.diags().error(Code::E0410, c.loc, {c.name});
                return Value::error();
            }
        segs.push_back(b);
    }
    return profile_of(std::move(segs));
}

// point(p, i, t) and tangent(p, i, t): segment i in Bernstein form.
Value evaluate_segment(Call& c, bool derivative) {
    if (!c.is(0, TypeName::Profile) || !c.is(2, TypeName::Float)) return Value::error();
    const ProfileVal& prof = c.args[0].profile();
    long long i;
    if (!c.ev.whole_number(c.args[1], c.locs[1], "a segment index", i)) return Value::error();
    if (i < 0 || i >= static_cast<long long>(prof.segments.size())) {
        c.ev.diags().error(Code::E0414, c.locs[1],
                           {std::to_string(i), "profile", std::to_string(prof.segments.size())});
        return Value::error();
    }
    const Bezier& b = prof.segments[static_cast<size_t>(i)];
    ir::NodeId t = c.args[2].num[0];
    if (c.g.is_const(t) && !(c.g.const_value(t) >= 0 && c.g.const_value(t) <= 1)) {
        c.ev.diags().error(Code::E0422, c.locs[2], {num_text(c.g.const_value(t))});
        return Value::error();
    }
    ir::NodeId s = c.sub(c.c(1.0), t); // 1 - t
    auto pw = [&](ir::NodeId x, int k) { return x == ir::kNoNode ? x : c.g.powi(x, k); };
    std::array<ir::NodeId, 3> out{ir::kNoNode, ir::kNoNode, ir::kNoNode};
    for (int d = 0; d < 2; ++d) {
        const std::array<double, 4>& p = d == 0 ? b.x : b.y;
        ir::NodeId r;
        if (p[0] == p[1] && p[1] == p[2] && p[2] == p[3]) {
            // A coordinate constant along the segment (a flat face of a
            // revolved profile, a vertical edge): the Bernstein weights sum
            // to 1, so it is that constant exactly. Written out, their sum
            // would only be 1 at the ends in double, and interval code would
            // give it the width of the whole form.
            r = c.c(derivative ? 0.0 : p[0]);
        } else if (!derivative) {
            // P(t) = (1-t)^3 P0 + 3(1-t)^2 t P1 + 3(1-t) t^2 P2 + t^3 P3
            r = c.mul(c.c(p[0]), pw(s, 3));
            r = c.add(r, c.mul(c.c(3 * p[1]), c.mul(pw(s, 2), t)));
            r = c.add(r, c.mul(c.c(3 * p[2]), c.mul(s, pw(t, 2))));
            r = c.add(r, c.mul(c.c(p[3]), pw(t, 3)));
        } else {
            // P'(t) = 3(1-t)^2 (P1-P0) + 6(1-t) t (P2-P1) + 3 t^2 (P3-P2)
            r = c.mul(c.c(3 * (p[1] - p[0])), pw(s, 2));
            r = c.add(r, c.mul(c.c(6 * (p[2] - p[1])), c.mul(s, t)));
            r = c.add(r, c.mul(c.c(3 * (p[3] - p[2])), pw(t, 2)));
        }
        out[d] = r;
    }
    return c.vec(2, out);
}

// Patches of solid(...): patches, solids and (nested) lists of them.
bool collect_patches(Call& c, const Value& v, Loc at, std::vector<PatchPtr>& out, int depth) {
    if (v.is_error()) return false;
    switch (v.type) {
    case Type::Patch:
        out.push_back(v.patch());
        return true;
    case Type::Solid:
        for (const PatchPtr& p : v.solid()->patches) out.push_back(p);
        return true;
    case Type::List:
        if (depth < 64) {
            for (const Value& item : v.list())
                if (!collect_patches(c, item, at, out, depth + 1)) return false;
            return true;
        }
        [[fallthrough]];
    default:
        c.ev.diags().error(
            Code::E0401, at,
            {"an argument of 'solid'", "patch, solid or a list of them", type_text(v.type)});
        return false;
    }
}

Value make_solid(Call& c) {
    auto s = std::make_shared<SolidVal>();
    s->loc = c.ev.source_loc(c.loc);
    for (size_t i = 0; i < c.args.size(); ++i)
        if (!collect_patches(c, c.args[i], c.locs[i], s->patches, 0)) return Value::error();
    if (s->patches.empty()) {
        c.ev.diags().error(Code::E0418, c.loc, {"solid", "patch"});
        return Value::error();
    }
    return Value::object<SolidVal>(Type::Solid, s);
}

CsgPtr leaf(const SolidPtr& s) {
    auto n = std::make_shared<CsgVal>();
    n->op = ir::CsgOp::Leaf;
    n->solid = s;
    n->loc = s->loc;
    return n;
}

CsgPtr node(ir::CsgOp op, CsgPtr l, CsgPtr r, const ir::SourceLoc& loc) {
    auto n = std::make_shared<CsgVal>();
    n->op = op;
    n->left = std::move(l);
    n->right = std::move(r);
    n->loc = loc;
    return n;
}

// The operands of union/intersection/difference, as CSG trees; union and
// intersection also take them as one list.
bool csg_operands(Call& c, bool allow_list, std::vector<CsgPtr>& out) {
    bool from_list = allow_list && c.args.size() == 1 && c.args[0].type == Type::List;
    const std::vector<Value>& items = from_list ? c.args[0].list() : c.args;
    for (size_t i = 0; i < items.size(); ++i) {
        const Value& v = items[i];
        Loc at = from_list ? c.locs[0] : c.locs[i];
        if (v.is_error()) return false;
        if (v.type == Type::Solid) {
            out.push_back(leaf(v.solid()));
        } else if (v.type == Type::Csg) {
            out.push_back(v.csg());
        } else {
            c.ev.diags().error(
                Code::E0401, at,
                {"an operand of '" + std::string(c.name) + "'", "solid or csg", type_text(v.type)});
            return false;
        }
    }
    if (out.empty()) {
        c.ev.diags().error(Code::E0418, c.loc, {c.name, "operand"});
        return false;
    }
    return true;
}

// A balanced tree over ops[lo, hi), so a union of n solids is log n deep.
CsgPtr balanced(ir::CsgOp op, const std::vector<CsgPtr>& ops, size_t lo, size_t hi,
                const ir::SourceLoc& loc) {
    if (hi - lo == 1) return ops[lo];
    size_t mid = lo + (hi - lo) / 2;
    return node(op, balanced(op, ops, lo, mid, loc), balanced(op, ops, mid, hi, loc), loc);
}

Value csg(Call& c, ir::CsgOp op) {
    std::vector<CsgPtr> ops;
    if (!csg_operands(c, op != ir::CsgOp::Difference, ops)) return Value::error();
    ir::SourceLoc loc = c.ev.source_loc(c.loc);
    CsgPtr r;
    if (op == ir::CsgOp::Difference) {
        if (ops.size() < 2) {
            c.ev.diags().error(Code::E0403, c.loc,
                               {c.name, "at least 2", "s", std::to_string(ops.size())});
            return Value::error();
        }
        r = ops[0];
        for (size_t i = 1; i < ops.size(); ++i) r = node(op, r, ops[i], loc);
    } else {
        r = balanced(op, ops, 0, ops.size(), loc);
    }
    return Value::object<CsgVal>(Type::Csg, r);
}

// warp: maps every patch position through a function, keeping shared
// patches and solids shared.
class Warper {
  public:
    Warper(Call& c, const Value& fn) : c_(c), fn_(fn) {}

    PatchPtr patch(const PatchPtr& p) {
        if (auto it = patches_.find(p.get()); it != patches_.end()) return it->second;
        bool surface = c_.ev.in_surface();
        c_.ev.set_in_surface(true);
        Value pos = Value::vec(3, p->position);
        Value r = c_.ev.call_value(fn_, {pos}, c_.loc);
        c_.ev.set_in_surface(surface);
        if (r.is_error() ||
            !c_.ev.check_type(r, TypeName::Vec3, c_.locs[1], "the result of the warp function"))
            return nullptr;
        auto q = std::make_shared<PatchVal>(*p);
        q->position = r.num;
        patches_[p.get()] = q;
        return q;
    }

    SolidPtr solid(const SolidPtr& s) {
        if (auto it = solids_.find(s.get()); it != solids_.end()) return it->second;
        auto out = std::make_shared<SolidVal>();
        out->loc = s->loc;
        for (const PatchPtr& p : s->patches) {
            PatchPtr q = patch(p);
            if (!q) return nullptr;
            out->patches.push_back(q);
        }
        solids_[s.get()] = out;
        return out;
    }

    CsgPtr csg(const CsgPtr& n) {
        if (auto it = csgs_.find(n.get()); it != csgs_.end()) return it->second;
        auto out = std::make_shared<CsgVal>(*n);
        if (n->op == ir::CsgOp::Leaf) {
            out->solid = solid(n->solid);
            if (!out->solid) return nullptr;
        } else {
            out->left = csg(n->left);
            out->right = out->left ? csg(n->right) : nullptr;
            if (!out->right) return nullptr;
        }
        csgs_[n.get()] = out;
        return out;
    }

  private:
    Call& c_;
    const Value& fn_;
    std::map<const PatchVal*, PatchPtr> patches_;
    std::map<const SolidVal*, SolidPtr> solids_;
    std::map<const CsgVal*, CsgPtr> csgs_;
};

Value warp(Call& c) {
    if (!c.is(1, TypeName::Fn)) return Value::error();
    Warper w(c, c.args[1]);
    const Value& s = c.args[0];
    switch (s.type) {
    case Type::Patch:
        if (PatchPtr p = w.patch(s.patch())) return Value::object<PatchVal>(Type::Patch, p);
        return Value::error();
    case Type::Solid:
        if (SolidPtr p = w.solid(s.solid())) return Value::object<SolidVal>(Type::Solid, p);
        return Value::error();
    case Type::Csg:
        if (CsgPtr p = w.csg(s.csg())) return Value::object<CsgVal>(Type::Csg, p);
        return Value::error();
    default:
        c.ev.diags().error(Code::E0401, c.locs[0],
                           {c.what(0), "patch, solid or csg", type_text(s.type)});
        return Value::error();
    }
}

Value flip(Call& c) {
    const Value& s = c.args[0];
    auto flipped = [](const PatchPtr& p) {
        auto q = std::make_shared<PatchVal>(*p);
        q->flip = !q->flip;
        return PatchPtr(q);
    };
    if (s.type == Type::Patch) return Value::object<PatchVal>(Type::Patch, flipped(s.patch()));
    if (s.type == Type::Solid) {
        auto out = std::make_shared<SolidVal>(*s.solid());
        for (PatchPtr& p : out->patches) p = flipped(p);
        return Value::object<SolidVal>(Type::Solid, out);
    }
    c.ev.diags().error(Code::E0401, c.locs[0], {c.what(0), "patch or solid", type_text(s.type)});
    return Value::error();
}

Value concat(Call& c) {
    if (c.args[0].type == Type::Profile) {
        std::vector<Bezier> segs;
        for (size_t i = 0; i < c.args.size(); ++i) {
            if (!c.ev.check_type(c.args[i], TypeName::Profile, c.locs[i],
                                 [&] { return ordinal_arg(c.name, i); }))
                return Value::error();
            for (const Bezier& b : c.args[i].profile().segments) segs.push_back(b);
        }
        return profile_of(std::move(segs));
    }
    auto out = std::make_shared<ListVal>();
    for (size_t i = 0; i < c.args.size(); ++i) {
        if (!c.ev.check_type(c.args[i], TypeName::List, c.locs[i],
                             [&] { return ordinal_arg(c.name, i); }))
            return Value::error();
        for (const Value& v : c.args[i].list()) out->push_back(v);
    }
    return Value::object<ListVal>(Type::List, out);
}

} // namespace

Value Evaluator::call_builtin(int id, std::vector<Value>& args, const std::vector<Loc>& locs,
                              Loc loc) {
    Call c(*this, id, args, locs, loc);
    double x, lo, hi;
    switch (static_cast<BuiltinId>(id)) {
    case BuiltinId::Pi:
    case BuiltinId::AxisX:
    case BuiltinId::AxisY:
    case BuiltinId::AxisZ:
        break; // constants are not called: eval_name makes their values
    case BuiltinId::Sin:
        return smooth_unary(c, ir::Op::Sin);
    case BuiltinId::Cos:
        return smooth_unary(c, ir::Op::Cos);
    case BuiltinId::Tan:
        return smooth_unary(c, ir::Op::Tan);
    case BuiltinId::Asin:
        return smooth_unary(c, ir::Op::Asin);
    case BuiltinId::Acos:
        return smooth_unary(c, ir::Op::Acos);
    case BuiltinId::Atan:
        return smooth_unary(c, ir::Op::Atan);
    case BuiltinId::Exp:
        return smooth_unary(c, ir::Op::Exp);
    case BuiltinId::Log:
        return smooth_unary(c, ir::Op::Log);
    case BuiltinId::Sqrt:
        return smooth_unary(c, ir::Op::Sqrt);
    case BuiltinId::Atan2:
        if (!c.is(0, TypeName::Float) || !c.is(1, TypeName::Float)) return Value::error();
        if (known(args[0]) && known(args[1]) && number(args[0]) == 0 && number(args[1]) == 0) {
            c.domain_error("atan2(0, 0)", "y and x are both zero");
            return Value::error();
        }
        return c.scalar(c.op(ir::Op::Atan2, args[0].num[0], args[1].num[0]));
    case BuiltinId::Pow:
        return power(c);
    case BuiltinId::Abs:
        if (!c.known_float(0, x)) return Value::error();
        return c.num(std::fabs(x));
    case BuiltinId::Floor:
        if (!c.known_float(0, x)) return Value::error();
        return c.num(std::floor(x));
    case BuiltinId::Clamp:
        if (!c.known_float(0, x) || !c.known_float(1, lo) || !c.known_float(2, hi))
            return Value::error();
        return c.num(std::min(std::max(x, lo), hi));
    case BuiltinId::Min:
        return min_max(c, false);
    case BuiltinId::Max:
        return min_max(c, true);
    case BuiltinId::Dot:
        if (!vector_arg(c, 0) || !vector_arg(c, 1)) return Value::error();
        if (args[0].type != args[1].type) {
            diags_.error(Code::E0401, locs[1],
                         {c.what(1), type_text(args[0].type), type_text(args[1].type)});
            return Value::error();
        }
        return dot(c, args[0], args[1]);
    case BuiltinId::Cross: {
        if (!c.is(0, TypeName::Vec3) || !c.is(1, TypeName::Vec3)) return Value::error();
        const auto& a = args[0].num;
        const auto& b = args[1].num;
        return c.vec(3, {c.sub(c.mul(a[1], b[2]), c.mul(a[2], b[1])),
                         c.sub(c.mul(a[2], b[0]), c.mul(a[0], b[2])),
                         c.sub(c.mul(a[0], b[1]), c.mul(a[1], b[0]))});
    }
    case BuiltinId::Length: {
        if (!vector_arg(c, 0)) return Value::error();
        Value d = dot(c, args[0], args[0]);
        if (d.is_error()) return d;
        return c.scalar(c.op(ir::Op::Sqrt, d.num[0]));
    }
    case BuiltinId::Normalize: {
        if (!vector_arg(c, 0)) return Value::error();
        Value d = dot(c, args[0], args[0]);
        if (d.is_error()) return d;
        ir::NodeId len = c.op(ir::Op::Sqrt, d.num[0]);
        if (len == ir::kNoNode) return Value::error();
        std::array<ir::NodeId, 3> out{ir::kNoNode, ir::kNoNode, ir::kNoNode};
        for (int i = 0; i < args[0].width(); ++i) {
            out[i] = c.op(ir::Op::Div, args[0].num[i], len);
            if (out[i] == ir::kNoNode) return Value::error();
        }
        return c.vec(args[0].width(), out);
    }
    case BuiltinId::Len:
        if (args[0].type == Type::List) return c.num(static_cast<double>(args[0].list().size()));
        if (args[0].width() >= 2) return c.num(args[0].width());
        diags_.error(Code::E0401, locs[0], {c.what(0), "list or vector", type_text(args[0].type)});
        return Value::error();
    case BuiltinId::Concat:
        return concat(c);
    case BuiltinId::Bezier2:
        return bezier2(c);
    case BuiltinId::Bspline2:
        return bspline2(c);
    case BuiltinId::Segments:
        if (!c.is(0, TypeName::Profile)) return Value::error();
        return c.num(static_cast<double>(args[0].profile().segments.size()));
    case BuiltinId::Point:
        return evaluate_segment(c, false);
    case BuiltinId::Tangent:
        return evaluate_segment(c, true);
    case BuiltinId::Solid:
        return make_solid(c);
    case BuiltinId::Warp:
        return warp(c);
    case BuiltinId::Flip:
        return flip(c);
    case BuiltinId::Union:
        return csg(c, ir::CsgOp::Union);
    case BuiltinId::Intersection:
        return csg(c, ir::CsgOp::Intersection);
    case BuiltinId::Difference:
        return csg(c, ir::CsgOp::Difference);
    }
    return Value::error();
}

} // namespace shapes::front
