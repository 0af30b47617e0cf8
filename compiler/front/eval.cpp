// The evaluator's core: expressions, calls, top-level values and patches. The
// builtins are in builtins.cpp. See eval.hpp for the invariants.
#include "eval.hpp"

#include "builtins.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

namespace shapes::front {

namespace {

std::string num_text(double v) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

// Increments a counter for the lifetime of a scope.
struct Counted {
    int& n;
    explicit Counted(int& counter) : n(counter) { ++n; }
    ~Counted() { --n; }
};

// Records a call on the diagnostics' call stack for the lifetime of a scope,
// so errors inside inlined bodies carry their call chain.
struct InCall {
    std::vector<CallSite>& stack;
    InCall(Diagnostics& d, std::string_view callee, Loc loc) : stack(d.call_stack()) {
        stack.push_back({callee, loc});
    }
    ~InCall() { stack.pop_back(); }
};

ir::Op arith_op(Tok t) {
    switch (t) {
    case Tok::Plus:
        return ir::Op::Add;
    case Tok::Minus:
        return ir::Op::Sub;
    case Tok::Star:
        return ir::Op::Mul;
    default:
        return ir::Op::Div;
    }
}

} // namespace

const char* type_text(Type t) {
    switch (t) {
    case Type::Error:
        return "error";
    case Type::Float:
        return "float";
    case Type::Bool:
        return "bool";
    case Type::Vec2:
        return "vec2";
    case Type::Vec3:
        return "vec3";
    case Type::List:
        return "list";
    case Type::Profile:
        return "profile";
    case Type::Patch:
        return "patch";
    case Type::Solid:
        return "solid";
    case Type::Csg:
        return "csg";
    case Type::Fn:
        return "fn";
    }
    return "?";
}

Evaluator::Evaluator(ir::Graph& graph, Diagnostics& diags, const Options& options)
    : graph_(graph), diags_(diags), options_(options) {}

void Evaluator::set_override(const Decl* param, Value value, Loc loc) {
    overrides_[param] = Override{std::move(value), loc};
}

ir::SourceLoc Evaluator::source_loc(Loc loc) const {
    ir::SourceLoc s;
    if (loc.file >= 0) s.file = diags_.file_name(loc.file);
    s.line = loc.line;
    s.col = loc.col;
    return s;
}

bool Evaluator::known(const Value& v) const {
    int w = v.width();
    if (w == 0) return false;
    for (int i = 0; i < w; ++i)
        if (!graph_.is_const(v.num[i])) return false;
    return true;
}

ir::NodeId Evaluator::op(ir::Op o, ir::NodeId a, ir::NodeId b, Loc loc, const char* what) {
    if (o == ir::Op::Div && graph_.is_const(b) && graph_.const_value(b) == 0.0) {
        diags_.error(Code::E0409, loc);
        return ir::kNoNode;
    }
    ir::NodeId r = graph_.make(o, a, b);
    if (!graph_.is_const(r) && !graph_.depends_on_var(r)) {
        diags_.error(Code::E0410, loc, {what});
        return ir::kNoNode;
    }
    return r;
}

bool Evaluator::conforms(const Value& v, TypeName t) {
    if (v.is_error()) return true;
    switch (t) {
    case TypeName::Any:
        return true;
    case TypeName::Float:
        return v.type == Type::Float;
    case TypeName::Bool:
        return v.type == Type::Bool;
    case TypeName::Vec2:
        return v.type == Type::Vec2;
    case TypeName::Vec3:
        return v.type == Type::Vec3;
    case TypeName::List:
        return v.type == Type::List;
    case TypeName::Profile:
        return v.type == Type::Profile;
    case TypeName::Patch:
        return v.type == Type::Patch;
    case TypeName::Solid:
        return v.type == Type::Solid;
    case TypeName::Csg:
        return v.type == Type::Csg || v.type == Type::Solid;
    case TypeName::Fn:
        return v.type == Type::Fn;
    }
    return false;
}

void Evaluator::type_error(const Value& v, TypeName t, Loc loc, const std::string& what) {
    diags_.error(Code::E0401, loc, {what, type_text(t), type_text(v.type)});
}

bool Evaluator::whole_number(const Value& v, Loc loc, const std::string& what, long long& out) {
    if (v.is_error()) return false;
    if (v.type != Type::Float) {
        diags_.error(Code::E0401, loc, {what, "float", type_text(v.type)});
        return false;
    }
    if (!known(v)) {
        diags_.error(Code::E0407, loc, {what});
        return false;
    }
    double x = number(v);
    if (x != std::floor(x) || std::fabs(x) > 9.0e15) {
        diags_.error(Code::E0415, loc, {what, num_text(x)});
        return false;
    }
    out = static_cast<long long>(x);
    return true;
}

void Evaluator::step(Loc loc) {
    if (++steps_ > options_.max_steps) {
        diags_.error(Code::E0502, loc, {std::to_string(options_.max_steps)});
        throw Abort{};
    }
    if (static_cast<long>(graph_.size()) > options_.max_nodes) {
        diags_.error(Code::E0503, loc, {std::to_string(options_.max_nodes)});
        throw Abort{};
    }
}

// ---- top-level values ----

Value Evaluator::global(const Decl& d) {
    if (d.kind == DeclKind::Fn) {
        auto fn = std::make_shared<FnVal>();
        fn->decl = &d;
        return Value::object<FnVal>(Type::Fn, fn);
    }
    if (auto it = globals_.find(&d); it != globals_.end()) return it->second;
    for (size_t i = 0; i < evaluating_.size(); ++i) {
        if (evaluating_[i] != &d) continue;
        std::string chain;
        for (size_t j = i; j < evaluating_.size(); ++j) chain += evaluating_[j]->name + " -> ";
        diags_.error(Code::E0309, d.loc, {d.name, chain + d.name});
        return Value::error();
    }
    evaluating_.push_back(&d);
    bool surface = in_surface_;
    in_surface_ = false; // a top-level value never sees patch parameters
    // Nor is it inside the calls that first needed it: errors in it get no chain.
    std::vector<CallSite> calls;
    calls.swap(diags_.call_stack());
    Frame frame(static_cast<size_t>(d.frame_size));
    Value v = eval(*d.value, frame);
    calls.swap(diags_.call_stack());
    in_surface_ = surface;
    evaluating_.pop_back();
    if (!check_type(v, d.type, d.value->loc, [&] { return "'" + d.name + "'"; }))
        v = Value::error();
    if (d.kind == DeclKind::Param && !v.is_error() && v.type != Type::Bool && v.width() == 0) {
        diags_.error(Code::E0401, d.value->loc,
                     {"param '" + d.name + "'", "float, bool, vec2 or vec3", type_text(v.type)});
        v = Value::error();
    }
    if (auto ov = overrides_.find(&d); ov != overrides_.end() && !v.is_error()) {
        const Value& o = ov->second.value;
        if (o.type != v.type)
            diags_.error(Code::E0401, ov->second.loc,
                         {"-D " + d.name, type_text(v.type), type_text(o.type)});
        else
            v = o;
    }
    globals_[&d] = v;
    return v;
}

// ---- expressions ----

Value Evaluator::eval(const Expr& e, Frame& frame) {
    step(e.loc);
    Counted depth(eval_depth_);
    if (eval_depth_ > options_.max_eval_depth) {
        diags_.error(Code::E0504, e.loc, {std::to_string(options_.max_eval_depth)});
        throw Abort{};
    }
    switch (e.kind) {
    case ExprKind::Number:
        return constant(e.number);
    case ExprKind::Bool:
        return Value::of_bool(e.boolean);
    case ExprKind::Name:
        return eval_name(e, frame);
    case ExprKind::Tuple: {
        std::array<ir::NodeId, 3> comps{ir::kNoNode, ir::kNoNode, ir::kNoNode};
        bool ok = true;
        for (size_t i = 0; i < e.items.size(); ++i) {
            Value c = eval(*e.items[i], frame);
            ok &= !c.is_error() &&
                  check_type(c, TypeName::Float, e.items[i]->loc, "a component of a tuple");
            comps[i] = c.num[0];
        }
        if (!ok) return Value::error();
        return Value::vec(static_cast<int>(e.items.size()), comps);
    }
    case ExprKind::List: {
        auto list = std::make_shared<ListVal>();
        list->reserve(e.items.size());
        for (const ExprPtr& item : e.items) list->push_back(eval(*item, frame));
        return Value::object<ListVal>(Type::List, list);
    }
    case ExprKind::Comprehension: {
        auto list = std::make_shared<ListVal>();
        comprehension(e, 0, frame, *list);
        return Value::object<ListVal>(Type::List, list);
    }
    case ExprKind::Unary:
        return eval_unary(e, frame);
    case ExprKind::Binary:
        return eval_binary(e, frame);
    case ExprKind::Call:
        return eval_call(e, frame);
    case ExprKind::Index:
        return eval_index(e, frame);
    case ExprKind::Member:
        return eval_member(e, frame);
    case ExprKind::If: {
        Value c = eval(*e.a, frame);
        if (c.is_error()) return c;
        if (c.type != Type::Bool) {
            diags_.error(Code::E0401, e.a->loc,
                         {"the condition of 'if'", "bool", type_text(c.type)});
            return Value::error();
        }
        return eval(c.boolean ? *e.b : *e.c, frame);
    }
    case ExprKind::Block:
        return eval_block(e, frame);
    case ExprKind::Lambda: {
        auto fn = std::make_shared<FnVal>();
        fn->lambda = &e;
        for (const Capture& c : e.captures) fn->captures.push_back(frame[c.outer_slot]);
        return Value::object<FnVal>(Type::Fn, fn);
    }
    case ExprKind::Patch:
        return eval_patch(e, frame);
    }
    return Value::error();
}

Value Evaluator::eval_name(const Expr& e, Frame& frame) {
    switch (e.ref.kind) {
    case Ref::Local:
        return frame[e.ref.slot];
    case Ref::Global:
        return global(*e.ref.decl);
    case Ref::Builtin: {
        int id = e.ref.slot;
        switch (static_cast<BuiltinId>(id)) {
        case BuiltinId::Pi:
            return constant(std::numbers::pi);
        case BuiltinId::AxisX:
            return Value::vec(3, {constant(1).num[0], constant(0).num[0], constant(0).num[0]});
        case BuiltinId::AxisY:
            return Value::vec(3, {constant(0).num[0], constant(1).num[0], constant(0).num[0]});
        case BuiltinId::AxisZ:
            return Value::vec(3, {constant(0).num[0], constant(0).num[0], constant(1).num[0]});
        default:
            break;
        }
        auto fn = std::make_shared<FnVal>();
        fn->builtin = id;
        return Value::object<FnVal>(Type::Fn, fn);
    }
    case Ref::Unresolved:
        break;
    }
    return Value::error(); // reported by the resolver
}

Value Evaluator::eval_unary(const Expr& e, Frame& frame) {
    Value v = eval(*e.a, frame);
    if (v.is_error()) return v;
    if (e.op == Tok::Bang) {
        if (v.type != Type::Bool) {
            diags_.error(Code::E0401, e.loc, {"the operand of '!'", "bool", type_text(v.type)});
            return Value::error();
        }
        return Value::of_bool(!v.boolean);
    }
    int w = v.width();
    if (w == 0) {
        diags_.error(Code::E0401, e.loc,
                     {"the operand of unary '-'", "float or vector", type_text(v.type)});
        return Value::error();
    }
    Value r = v;
    for (int i = 0; i < w; ++i) r.num[i] = graph_.neg(v.num[i]);
    return r;
}

Value Evaluator::eval_binary(const Expr& e, Frame& frame) {
    if (e.op == Tok::AndAnd || e.op == Tok::OrOr) {
        const std::string spelling = tok_spelling(e.op);
        Value l = eval(*e.a, frame);
        if (l.is_error()) return l;
        if (l.type != Type::Bool) {
            diags_.error(Code::E0401, e.a->loc,
                         {"the left operand of '" + spelling + "'", "bool", type_text(l.type)});
            return Value::error();
        }
        if (l.boolean == (e.op == Tok::OrOr)) return l; // short circuit
        Value r = eval(*e.b, frame);
        if (!r.is_error() && r.type != Type::Bool) {
            diags_.error(Code::E0401, e.b->loc,
                         {"the right operand of '" + spelling + "'", "bool", type_text(r.type)});
            return Value::error();
        }
        return r;
    }
    Value l = eval(*e.a, frame);
    Value r = eval(*e.b, frame);
    if (l.is_error() || r.is_error()) return Value::error();
    switch (e.op) {
    case Tok::Plus:
    case Tok::Minus:
    case Tok::Star:
    case Tok::Slash:
        return arith(e.op, l, r, e.loc);
    default:
        return compare(e.op, l, r, e.loc);
    }
}

Value Evaluator::arith(Tok t, const Value& a, const Value& b, Loc loc) {
    const std::string spelling = tok_spelling(t);
    int wa = a.width(), wb = b.width();
    if (wa == 0 || wb == 0) {
        diags_.error(
            Code::E0401, loc,
            {std::string(wa == 0 ? "the left" : "the right") + " operand of '" + spelling + "'",
             "float or vector", type_text(wa == 0 ? a.type : b.type)});
        return Value::error();
    }
    ir::Op o = arith_op(t);
    int w = std::max(wa, wb);
    bool scale = (o == ir::Op::Mul && (wa == 1 || wb == 1)) || (o == ir::Op::Div && wb == 1);
    if (wa != wb && !scale) {
        diags_.error(Code::E0401, loc,
                     {"the right operand of '" + spelling + "'",
                      std::string(type_text(a.type)) +
                          (wa > 1 && (o == ir::Op::Mul || o == ir::Op::Div) ? " or float" : ""),
                      type_text(b.type)});
        return Value::error();
    }
    std::array<ir::NodeId, 3> comps{ir::kNoNode, ir::kNoNode, ir::kNoNode};
    for (int i = 0; i < w; ++i) {
        ir::NodeId x = a.num[wa == 1 ? 0 : i];
        ir::NodeId y = b.num[wb == 1 ? 0 : i];
        comps[i] = op(o, x, y, loc, spelling.c_str());
        if (comps[i] == ir::kNoNode) return Value::error();
    }
    return w == 1 ? Value::scalar(comps[0]) : Value::vec(w, comps);
}

Value Evaluator::compare(Tok t, const Value& a, const Value& b, Loc loc) {
    const std::string spelling = tok_spelling(t);
    if (t == Tok::EqEq || t == Tok::NotEq) {
        if (a.type != b.type) {
            diags_.error(
                Code::E0401, loc,
                {"the right operand of '" + spelling + "'", type_text(a.type), type_text(b.type)});
            return Value::error();
        }
        // Floats or bools only: vectors are compared by components.
        bool equal;
        if (a.type == Type::Bool) {
            equal = a.boolean == b.boolean;
        } else if (a.type == Type::Float) {
            if (!known(a) || !known(b)) {
                diags_.error(Code::E0407, loc, {"an operand of '" + spelling + "'"});
                return Value::error();
            }
            equal = number(a) == number(b);
        } else {
            diags_.error(Code::E0401, loc,
                         {"an operand of '" + spelling + "'", "float or bool", type_text(a.type)});
            return Value::error();
        }
        return Value::of_bool(equal == (t == Tok::EqEq));
    }
    for (const Value* v : {&a, &b}) {
        if (v->type != Type::Float) {
            diags_.error(Code::E0401, loc,
                         {"an operand of '" + spelling + "'", "float", type_text(v->type)});
            return Value::error();
        }
        if (!known(*v)) {
            diags_.error(Code::E0407, loc, {"an operand of '" + spelling + "'"});
            return Value::error();
        }
    }
    double x = number(a), y = number(b);
    switch (t) {
    case Tok::Lt:
        return Value::of_bool(x < y);
    case Tok::Le:
        return Value::of_bool(x <= y);
    case Tok::Gt:
        return Value::of_bool(x > y);
    default:
        return Value::of_bool(x >= y);
    }
}

Value Evaluator::eval_index(const Expr& e, Frame& frame) {
    Value base = eval(*e.a, frame);
    Value index = eval(*e.b, frame);
    if (base.is_error() || index.is_error()) return Value::error();
    long long n;
    const char* kind;
    if (base.type == Type::List) {
        n = static_cast<long long>(base.list().size());
        kind = "list";
    } else if (base.width() >= 2) {
        n = base.width();
        kind = type_text(base.type);
    } else {
        diags_.error(Code::E0401, e.a->loc,
                     {"the indexed value", "list or vector", type_text(base.type)});
        return Value::error();
    }
    long long i;
    if (!whole_number(index, e.b->loc, "an index", i)) return Value::error();
    if (i < 0 || i >= n) {
        diags_.error(Code::E0414, e.b->loc, {std::to_string(i), kind, std::to_string(n)});
        return Value::error();
    }
    if (base.type == Type::List) return base.list()[static_cast<size_t>(i)];
    return Value::scalar(base.num[static_cast<size_t>(i)]);
}

Value Evaluator::eval_member(const Expr& e, Frame& frame) {
    Value v = eval(*e.a, frame);
    if (v.is_error()) return v;
    int w = v.width();
    std::string what = std::string("a value of type ") + type_text(v.type);
    if (w < 2 || e.name.empty() || e.name.size() > 3) {
        diags_.error(Code::E0417, e.loc, {what, e.name});
        return Value::error();
    }
    std::array<ir::NodeId, 3> comps{ir::kNoNode, ir::kNoNode, ir::kNoNode};
    for (size_t i = 0; i < e.name.size(); ++i) {
        int k = e.name[i] == 'x' ? 0 : e.name[i] == 'y' ? 1 : e.name[i] == 'z' ? 2 : 3;
        if (k >= w) {
            diags_.error(Code::E0417, e.loc, {what, e.name});
            return Value::error();
        }
        comps[i] = v.num[k];
    }
    if (e.name.size() == 1) return Value::scalar(comps[0]);
    return Value::vec(static_cast<int>(e.name.size()), comps);
}

bool Evaluator::lets(const std::vector<LetStmt>& ls, Frame& frame) {
    bool ok = true;
    for (const LetStmt& s : ls) {
        Value v = eval(*s.value, frame);
        if (!check_type(v, s.type, s.value->loc, [&] { return "'" + s.name + "'"; }))
            v = Value::error();
        ok &= !v.is_error();
        frame[s.slot] = std::move(v);
    }
    return ok;
}

Value Evaluator::eval_block(const Expr& e, Frame& frame) {
    lets(e.lets, frame);
    return eval(*e.a, frame);
}

void Evaluator::comprehension(const Expr& e, size_t k, Frame& frame, ListVal& out) {
    if (k == e.clauses.size()) {
        out.push_back(eval(*e.a, frame));
        return;
    }
    const ForClause& c = e.clauses[k];
    Value lo = eval(*c.lo, frame);
    if (!c.hi) {
        if (lo.is_error()) return;
        if (lo.type != Type::List) {
            diags_.error(Code::E0401, c.lo->loc,
                         {"the value a 'for' iterates over", "list or range", type_text(lo.type)});
            return;
        }
        Value keep = lo; // the list stays alive while its items are bound
        for (const Value& item : keep.list()) {
            frame[c.slot] = item;
            comprehension(e, k + 1, frame, out);
        }
        return;
    }
    Value hi = eval(*c.hi, frame);
    long long a, b;
    bool ok_lo = whole_number(lo, c.lo->loc, "a loop bound", a);
    bool ok_hi = whole_number(hi, c.hi->loc, "a loop bound", b);
    if (!ok_lo || !ok_hi) return;
    long long count = b - a + (c.inclusive ? 1 : 0);
    if (count <= 0) return;
    if (count > options_.max_steps - steps_) {
        diags_.error(Code::E0502, c.loc, {std::to_string(options_.max_steps)});
        throw Abort{};
    }
    for (long long i = 0; i < count; ++i) {
        frame[c.slot] = constant(static_cast<double>(a + i));
        comprehension(e, k + 1, frame, out);
    }
}

Value Evaluator::eval_patch(const Expr& e, Frame& frame) {
    if (in_surface_) {
        diags_.error(Code::E0419, e.loc);
        return Value::error();
    }
    if (e.patch_params.size() != 2) return Value::error(); // reported by the parser
    auto p = std::make_shared<PatchVal>();
    p->loc = source_loc(e.loc);
    bool ok = true;
    for (size_t k = 0; k < 2; ++k) {
        const PatchParam& pp = e.patch_params[k];
        Value lo = eval(*pp.lo, frame);
        Value hi = eval(*pp.hi, frame);
        bool bounds_ok = true;
        for (const auto& [v, at] : {std::pair{&lo, pp.lo->loc}, std::pair{&hi, pp.hi->loc}}) {
            if (v->is_error() || !check_type(*v, TypeName::Float, at, "a patch domain bound")) {
                bounds_ok = false;
            } else if (!known(*v)) {
                diags_.error(Code::E0407, at, {"a patch domain bound"});
                bounds_ok = false;
            }
        }
        if (!bounds_ok) {
            ok = false;
            continue;
        }
        ir::ParamDomain d{pp.name, number(lo), number(hi), pp.periodic};
        if (!(d.lo < d.hi)) {
            diags_.error(Code::E0411, pp.loc, {pp.name, num_text(d.lo), num_text(d.hi)});
            ok = false;
        }
        (k == 0 ? p->u : p->v) = d;
    }
    if (!ok) return Value::error();
    in_surface_ = true;
    frame[e.patch_params[0].slot] = Value::scalar(graph_.var(0));
    frame[e.patch_params[1].slot] = Value::scalar(graph_.var(1));
    bool has_position = false;
    for (const PatchItem& item : e.patch_items) {
        Value v = eval(*item.value, frame);
        if (item.is_let) {
            if (!check_type(v, item.type, item.value->loc, [&] { return "'" + item.name + "'"; }))
                v = Value::error();
            ok &= !v.is_error();
            frame[item.slot] = std::move(v);
        } else if (v.is_error()) {
            ok = false;
        } else if (item.name == "position") {
            has_position = true;
            if (check_type(v, TypeName::Vec3, item.value->loc, "the field 'position'"))
                p->position = v.num;
            else
                ok = false;
        } else if (v.width() > 0) {
            p->attributes.push_back(ir::Attribute{item.name, v.width(), v.num});
        } else {
            diags_.error(
                Code::E0401, item.value->loc,
                {"the attribute '" + item.name + "'", "float, vec2 or vec3", type_text(v.type)});
            ok = false;
        }
    }
    in_surface_ = false;
    if (!ok || !has_position) return Value::error();
    return Value::object<PatchVal>(Type::Patch, p);
}

// ---- calls ----

Value Evaluator::eval_call(const Expr& e, Frame& frame) {
    Value callee = eval(*e.a, frame);
    std::vector<Value> args;
    args.reserve(e.items.size());
    bool ok = !callee.is_error();
    for (const ExprPtr& arg : e.items) {
        args.push_back(eval(*arg, frame));
        ok &= !args.back().is_error();
    }
    if (!ok) return Value::error();
    ArgShape shape{e.arg_names, e.arg_locs, e.loc};
    return apply(callee, args, shape);
}

Value Evaluator::call_value(const Value& fn, std::vector<Value> args, Loc loc) {
    std::vector<std::string> names(args.size());
    std::vector<Loc> locs(args.size(), loc);
    ArgShape shape{names, locs, loc};
    return apply(fn, args, shape);
}

Value Evaluator::apply(const Value& callee, std::vector<Value>& args, const ArgShape& shape) {
    if (callee.type != Type::Fn) {
        diags_.error(Code::E0413, shape.loc, {type_text(callee.type)});
        return Value::error();
    }
    const FnVal& fn = callee.fn();
    std::vector<int> param_of_arg;
    if (fn.builtin >= 0) {
        Signature sig = signature_of_builtin(fn.builtin);
        if (!match_arguments(sig, shape, diags_, param_of_arg)) return Value::error();
        if (sig.max_args < 0) return call_builtin(fn.builtin, args, shape.locs, shape.loc);
        std::vector<Value> ordered(sig.params.size());
        std::vector<Loc> locs(sig.params.size(), shape.loc);
        for (size_t i = 0; i < args.size(); ++i) {
            ordered[param_of_arg[i]] = std::move(args[i]);
            locs[param_of_arg[i]] = shape.locs[i];
        }
        return call_builtin(fn.builtin, ordered, locs, shape.loc);
    }
    if (fn.decl) {
        if (!match_arguments(signature_of(*fn.decl), shape, diags_, param_of_arg))
            return Value::error();
        return call_fn(*fn.decl, args, param_of_arg, shape);
    }
    if (!match_arguments(signature_of_lambda(*fn.lambda), shape, diags_, param_of_arg))
        return Value::error();
    return call_lambda(fn, args, param_of_arg, shape);
}

Value Evaluator::call_fn(const Decl& fn, std::vector<Value>& args,
                         const std::vector<int>& param_of_arg, const ArgShape& shape) {
    for (size_t i = 0; i < active_fns_.size(); ++i) {
        if (active_fns_[i] != &fn) continue;
        std::string chain;
        for (size_t j = i; j < active_fns_.size(); ++j) chain += active_fns_[j]->name + " -> ";
        diags_.error(Code::E0505, shape.loc, {fn.name, chain + fn.name});
        return Value::error();
    }
    if (call_depth_ >= options_.max_call_depth) {
        diags_.error(Code::E0501, shape.loc, {std::to_string(options_.max_call_depth)});
        throw Abort{};
    }
    Frame frame(static_cast<size_t>(fn.frame_size));
    std::vector<bool> bound(fn.params.size(), false);
    bool ok = true;
    for (size_t i = 0; i < args.size(); ++i) {
        const Param& p = fn.params[param_of_arg[i]];
        ok &= check_type(args[i], p.type, shape.locs[i],
                         [&] { return "argument '" + p.name + "' of '" + fn.name + "'"; });
        frame[p.slot] = std::move(args[i]);
        bound[param_of_arg[i]] = true;
    }
    if (!ok) return Value::error();
    Counted depth(call_depth_);
    InCall in_call(diags_, fn.name, shape.loc);
    active_fns_.push_back(&fn);
    struct Pop {
        std::vector<const Decl*>& v;
        ~Pop() { v.pop_back(); }
    } pop{active_fns_};
    for (size_t k = 0; k < fn.params.size(); ++k) {
        if (bound[k]) continue;
        const Param& p = fn.params[k];
        Value v = eval(*p.default_value, frame);
        if (!check_type(v, p.type, p.default_value->loc,
                        [&] { return "the default of '" + p.name + "' in '" + fn.name + "'"; }))
            return Value::error();
        frame[p.slot] = std::move(v);
    }
    Value result = eval(*fn.value, frame);
    const Expr& body = *fn.value;
    Loc at = body.kind == ExprKind::Block && body.a ? body.a->loc : body.loc;
    if (!check_type(result, fn.type, at, [&] { return "the result of '" + fn.name + "'"; }))
        return Value::error();
    return result;
}

Value Evaluator::call_lambda(const FnVal& fn, std::vector<Value>& args,
                             const std::vector<int>& param_of_arg, const ArgShape& shape) {
    if (call_depth_ >= options_.max_call_depth) {
        diags_.error(Code::E0501, shape.loc, {std::to_string(options_.max_call_depth)});
        throw Abort{};
    }
    const Expr& lambda = *fn.lambda;
    Frame frame(static_cast<size_t>(lambda.frame_size));
    for (size_t k = 0; k < lambda.captures.size(); ++k)
        frame[lambda.captures[k].inner_slot] = fn.captures[k];
    bool ok = true;
    for (size_t i = 0; i < args.size(); ++i) {
        const Param& p = lambda.params[param_of_arg[i]];
        ok &= check_type(args[i], p.type, shape.locs[i],
                         [&] { return "argument '" + p.name + "' of a lambda"; });
        frame[p.slot] = std::move(args[i]);
    }
    if (!ok) return Value::error();
    Counted depth(call_depth_);
    InCall in_call(diags_, "a lambda", shape.loc);
    return eval(*lambda.a, frame);
}

} // namespace shapes::front
