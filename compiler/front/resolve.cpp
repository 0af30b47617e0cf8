// Name resolution and static checks; see resolve.hpp for what is checked.
//
// Scopes: a stack of "units" (a fn body, a lambda, or a top-level
// initializer), each a stack of (name, slot) bindings. A lambda that uses a
// local of an enclosing unit gets a capture: the outer slot's value is copied
// into a slot of the lambda's own frame when the lambda value is created
// (Lua's upvalues, minus mutation), so frames never outlive their call.
#include "resolve.hpp"

#include "builtins.hpp"

#include <map>
#include <set>

namespace shapes::front {

namespace {

class Resolver {
  public:
    explicit Resolver(Diagnostics& diags) : diags_(diags) {}

    void module(const Module& m) {
        module_ = &m;
        for (const DeclPtr& d : m.decls) decl(*d);
    }

    // Reports every cycle of references between top-level functions once.
    void check_recursion() {
        enum Color { White, Gray, Black };
        std::map<const Decl*, Color> color;
        for (const Decl* root : fn_order_) {
            if (color[root] != White) continue;
            // Iterative DFS: a long chain of functions must not overflow the stack.
            struct Frame {
                const Decl* fn;
                size_t next;
            };
            std::vector<Frame> stack{{root, 0}};
            color[root] = Gray;
            while (!stack.empty()) {
                Frame& top = stack.back();
                const auto& out = edges_[top.fn];
                if (top.next == out.size()) {
                    color[top.fn] = Black;
                    stack.pop_back();
                    continue;
                }
                const Edge& e = out[top.next++];
                if (color[e.to] == White) {
                    color[e.to] = Gray;
                    stack.push_back({e.to, 0});
                } else if (color[e.to] == Gray) {
                    std::string chain;
                    size_t i = 0;
                    while (stack[i].fn != e.to) ++i;
                    for (; i < stack.size(); ++i) chain += stack[i].fn->name + " -> ";
                    chain += e.to->name;
                    diags_.error(Code::E0305, e.loc, {e.to->name, chain});
                }
            }
        }
    }

  private:
    struct Unit {
        std::vector<std::pair<std::string, int>> names;
        int next_slot = 0;
        Expr* lambda = nullptr;
    };
    struct Edge {
        const Decl* to;
        Loc loc;
    };

    void decl(Decl& d) {
        switch (d.kind) {
        case DeclKind::Import:
            return;
        case DeclKind::Const:
        case DeclKind::Let:
        case DeclKind::Param:
        case DeclKind::Object:
            units_.push_back(Unit{});
            current_fn_ = nullptr;
            expr(*d.value);
            d.frame_size = units_.back().next_slot;
            units_.pop_back();
            return;
        case DeclKind::Fn:
            units_.push_back(Unit{});
            current_fn_ = &d;
            fn_order_.push_back(&d);
            edges_[&d];
            // Defaults see the top level, not the other parameters.
            for (Param& p : d.params)
                if (p.default_value) expr(*p.default_value);
            for (Param& p : d.params) param(p);
            expr(*d.value);
            d.frame_size = units_.back().next_slot;
            units_.pop_back();
            current_fn_ = nullptr;
            return;
        }
    }

    void param(Param& p) { p.slot = declare(p.name, 0, p.loc, "a parameter"); }

    // Binds `name` in the innermost scope, which began at names[mark]; two
    // bindings of one name in one scope are an error.
    int declare(const std::string& name, size_t mark, Loc loc, const char* what) {
        Unit& u = units_.back();
        for (size_t i = mark; i < u.names.size(); ++i)
            if (u.names[i].first == name)
                diags_.error(Code::E0302, loc,
                             {name, std::string(" in this scope (as ") + what + ")"});
        int slot = u.next_slot++;
        u.names.emplace_back(name, slot);
        return slot;
    }

    int lookup_local(size_t unit, const std::string& name) {
        Unit& u = units_[unit];
        for (auto it = u.names.rbegin(); it != u.names.rend(); ++it)
            if (it->first == name) return it->second;
        if (!u.lambda || unit == 0) return -1;
        int outer = lookup_local(unit - 1, name);
        if (outer < 0) return -1;
        for (const Capture& c : u.lambda->captures)
            if (c.outer_slot == outer) return c.inner_slot;
        int inner = u.next_slot++;
        u.lambda->captures.push_back({outer, inner});
        return inner;
    }

    // `callee`: the name is called here, which is the only use a builtin
    // function may have (builtins are not values; wrap one in a lambda).
    void name(Expr& e, bool callee) {
        if (int slot = lookup_local(units_.size() - 1, e.name); slot >= 0) {
            e.ref = Ref{Ref::Local, slot, nullptr};
            return;
        }
        if (auto it = module_->scope.find(e.name); it != module_->scope.end()) {
            e.ref = Ref{Ref::Global, -1, it->second};
            if (current_fn_ && it->second->kind == DeclKind::Fn)
                edges_[current_fn_].push_back({it->second, e.loc});
            return;
        }
        if (int id = find_builtin(e.name); id >= 0) {
            e.ref = Ref{Ref::Builtin, id, nullptr};
            if (!callee && builtin_info(id).min_args >= 0)
                diags_.error(Code::E0421, e.loc, {e.name, e.name});
            return;
        }
        std::vector<std::string> candidates;
        for (size_t u = units_.size(); u-- > 0;) {
            for (const auto& entry : units_[u].names) candidates.push_back(entry.first);
            if (!units_[u].lambda) break;
        }
        for (const auto& entry : module_->scope) candidates.push_back(entry.first);
        for (int id = 0; id < builtin_count(); ++id) candidates.push_back(builtin_info(id).name);
        diags_.error(Code::E0301, e.loc, {e.name, did_you_mean(e.name, candidates)});
    }

    size_t open_scope() { return units_.back().names.size(); }
    void close_scope(size_t mark) { units_.back().names.resize(mark); }

    void lets(std::vector<LetStmt>& ls, size_t mark) {
        for (LetStmt& s : ls) {
            expr(*s.value);
            s.slot = declare(s.name, mark, s.loc, "a let");
        }
    }

    void call(Expr& e) {
        if (e.a->kind == ExprKind::Name)
            name(*e.a, true);
        else
            expr(*e.a);
        for (ExprPtr& arg : e.items) expr(*arg);
        if (e.a->kind != ExprKind::Name) return;
        std::vector<int> unused;
        ArgShape shape{e.arg_names, e.arg_locs, e.loc};
        if (e.a->ref.kind == Ref::Global && e.a->ref.decl->kind == DeclKind::Fn)
            match_arguments(signature_of(*e.a->ref.decl), shape, diags_, unused);
        else if (e.a->ref.kind == Ref::Builtin && builtin_info(e.a->ref.slot).min_args >= 0)
            match_arguments(signature_of_builtin(e.a->ref.slot), shape, diags_, unused);
    }

    void patch(Expr& e) {
        for (PatchParam& p : e.patch_params) {
            expr(*p.lo);
            expr(*p.hi);
        }
        size_t mark = open_scope();
        for (PatchParam& p : e.patch_params)
            p.slot = declare(p.name, mark, p.loc, "a patch parameter");
        std::set<std::string> seen;
        for (PatchItem& item : e.patch_items) {
            expr(*item.value);
            if (item.is_let) {
                item.slot = declare(item.name, mark, item.loc, "a let");
                continue;
            }
            if (item.name == "normal")
                diags_.error(Code::E0423, item.loc);
            else if (!seen.insert(item.name).second)
                diags_.error(Code::E0420, item.loc, {item.name});
        }
        if (!seen.count("position")) diags_.error(Code::E0412, e.loc);
        close_scope(mark);
    }

    void expr(Expr& e) {
        switch (e.kind) {
        case ExprKind::Number:
        case ExprKind::Bool:
            return;
        case ExprKind::Name:
            return name(e, false);
        case ExprKind::Tuple:
        case ExprKind::List:
            for (ExprPtr& item : e.items) expr(*item);
            return;
        case ExprKind::Comprehension: {
            size_t mark = open_scope();
            for (ForClause& c : e.clauses) {
                expr(*c.lo);
                if (c.hi) expr(*c.hi);
                c.slot = declare(c.var, mark, c.loc, "a loop variable");
            }
            expr(*e.a);
            close_scope(mark);
            return;
        }
        case ExprKind::Unary:
        case ExprKind::Member:
            return expr(*e.a);
        case ExprKind::Binary:
        case ExprKind::Index:
            expr(*e.a);
            expr(*e.b);
            return;
        case ExprKind::Call:
            return call(e);
        case ExprKind::If:
            expr(*e.a);
            expr(*e.b);
            expr(*e.c);
            return;
        case ExprKind::Block: {
            size_t mark = open_scope();
            lets(e.lets, mark);
            expr(*e.a);
            close_scope(mark);
            return;
        }
        case ExprKind::Lambda:
            units_.push_back(Unit{});
            units_.back().lambda = &e;
            for (Param& p : e.params) param(p);
            expr(*e.a);
            e.frame_size = units_.back().next_slot;
            units_.pop_back();
            return;
        case ExprKind::Patch:
            return patch(e);
        }
    }

    Diagnostics& diags_;
    const Module* module_ = nullptr;
    std::vector<Unit> units_;
    const Decl* current_fn_ = nullptr;
    std::vector<const Decl*> fn_order_;
    std::map<const Decl*, std::vector<Edge>> edges_;
};

std::string count_text(int min, int max) {
    if (max < 0) return "at least " + std::to_string(min);
    if (min == max) return std::to_string(min);
    return std::to_string(min) + " to " + std::to_string(max);
}

} // namespace

void resolve_program(Program& program, Diagnostics& diags) {
    Resolver r(diags);
    for (auto& m : program.modules) r.module(*m);
    r.check_recursion();
}

Signature signature_of(const Decl& fn) {
    Signature s;
    s.name = fn.name;
    for (const Param& p : fn.params) {
        s.params.push_back(p.name);
        s.has_default.push_back(p.default_value != nullptr);
        if (!p.default_value) s.min_args = static_cast<int>(s.params.size());
    }
    s.max_args = static_cast<int>(s.params.size());
    return s;
}

Signature signature_of_lambda(const Expr& lambda) {
    Signature s;
    s.name = "lambda";
    for (const Param& p : lambda.params) {
        s.params.push_back(p.name);
        s.has_default.push_back(false);
    }
    s.min_args = s.max_args = static_cast<int>(s.params.size());
    return s;
}

Signature signature_of_builtin(int id) {
    const BuiltinInfo& info = builtin_info(id);
    Signature s;
    s.name = info.name;
    s.min_args = info.min_args;
    s.max_args = info.max_args;
    std::string_view names = info.params;
    while (!names.empty()) {
        size_t comma = names.find(',');
        s.params.emplace_back(names.substr(0, comma));
        s.has_default.push_back(static_cast<int>(s.params.size()) > info.min_args);
        names = comma == std::string_view::npos ? std::string_view() : names.substr(comma + 1);
    }
    return s;
}

bool match_arguments(const Signature& sig, const ArgShape& args, Diagnostics& diags,
                     std::vector<int>& param_of_arg) {
    const size_t n = args.names.size();
    param_of_arg.assign(n, -1);
    auto count_error = [&] {
        bool one = sig.max_args < 0 ? sig.min_args == 1 : sig.max_args == 1;
        diags.error(
            Code::E0403, args.loc,
            {sig.name, count_text(sig.min_args, sig.max_args), one ? "" : "s", std::to_string(n)});
    };
    bool ok = true;
    if (sig.max_args < 0) {
        for (size_t i = 0; i < n; ++i) {
            if (!args.names[i].empty()) {
                diags.error(Code::E0404, args.locs[i], {sig.name, args.names[i], ""});
                ok = false;
            }
            param_of_arg[i] = static_cast<int>(i);
        }
        if (static_cast<int>(n) < sig.min_args) {
            count_error();
            ok = false;
        }
        return ok;
    }
    std::vector<bool> bound(sig.params.size(), false);
    size_t positional = 0;
    bool any_named = false;
    for (size_t i = 0; i < n; ++i) {
        if (args.names[i].empty()) {
            if (positional < sig.params.size()) {
                param_of_arg[i] = static_cast<int>(positional);
                bound[positional] = true;
            }
            ++positional;
            continue;
        }
        any_named = true;
        const std::string& name = args.names[i];
        int p = -1;
        for (size_t k = 0; k < sig.params.size(); ++k)
            if (sig.params[k] == name) p = static_cast<int>(k);
        if (p < 0) {
            diags.error(Code::E0404, args.locs[i],
                        {sig.name, name, did_you_mean(name, sig.params)});
            ok = false;
        } else if (bound[p]) {
            diags.error(Code::E0405, args.locs[i], {name, sig.name});
            ok = false;
        } else {
            param_of_arg[i] = p;
            bound[p] = true;
        }
    }
    if (positional > sig.params.size() ||
        (!any_named && static_cast<int>(positional) < sig.min_args)) {
        count_error();
        return false;
    }
    for (size_t k = 0; k < sig.params.size(); ++k) {
        if (!bound[k] && !sig.has_default[k]) {
            diags.error(Code::E0406, args.loc, {sig.params[k], sig.name});
            ok = false;
        }
    }
    return ok;
}

} // namespace shapes::front
