// The compile-time evaluator: a staged partial evaluator from resolved ASTs to
// values whose floats are nodes of the scene's expression graph.
//
// Functions are inlined at every call (a fresh frame per call), comprehensions
// unrolled, `if` takes its one known branch, and arithmetic goes through the
// graph's constructors, which fold known numbers. Types are checked as values
// meet operators, typed parameters, return types and builtins.
//
// Invariants:
//  - only patch bodies (and warp functions applied to their positions) see
//    symbolic values: the two patch parameters are Var 0 and Var 1;
//  - every place that needs a known value (conditions, loop bounds, indices,
//    domain bounds, control points, non-smooth builtins) checks it;
//  - an error makes its expression poison (Type::Error), which propagates
//    silently; a resource limit (steps, graph nodes, call depth, nesting)
//    throws Abort, which ends the whole evaluation after one report;
//  - a top-level value is evaluated at most once (memoized), on first use; a
//    definition that needs its own value is an error.
#pragma once

#include "diagnostics.hpp"
#include "frontend.hpp"
#include "resolve.hpp"
#include "value.hpp"

#include <map>
#include <string>
#include <type_traits>
#include <vector>

namespace shapes::front {

class Evaluator {
  public:
    struct Abort {};

    Evaluator(ir::Graph& graph, Diagnostics& diags, const Options& options);

    // A -D override for a param declaration, where it came from on the command line.
    void set_override(const Decl* param, Value value, Loc loc);

    // The value of a top-level declaration (a fn is its function value).
    Value global(const Decl& d);

    // Calls a function value with positional arguments (used by builtins).
    Value call_value(const Value& fn, std::vector<Value> args, Loc loc);

    ir::Graph& graph() { return graph_; }
    Diagnostics& diags() { return diags_; }
    ir::SourceLoc source_loc(Loc loc) const;

    // ---- helpers shared with builtins.cpp ----
    bool known(const Value& v) const; // a float or vector of Const nodes
    double number(const Value& v) const { return graph_.const_value(v.num[0]); }
    Value constant(double x) { return Value::scalar(graph_.constant(x)); }
    // One scalar operation; reports division by zero and non-finite results of
    // known operands (returning kNoNode).
    ir::NodeId op(ir::Op op, ir::NodeId a, ir::NodeId b, Loc loc, const char* what);
    // True if `v` may be used where `t` is expected; poison conforms to everything.
    static bool conforms(const Value& v, TypeName t);
    void type_error(const Value& v, TypeName t, Loc loc, const std::string& what);
    // Reports E0401 unless `v` conforms to `t`. `what` names the checked value:
    // a string, or a callable making one (so no message is built on success).
    template <class What> bool check_type(const Value& v, TypeName t, Loc loc, What&& what) {
        if (conforms(v, t)) return true;
        if constexpr (std::is_invocable_v<What>)
            type_error(v, t, loc, what());
        else
            type_error(v, t, loc, what);
        return false;
    }
    // A known whole number, or an error (E0401 / E0407 / E0415); false on error.
    bool whole_number(const Value& v, Loc loc, const std::string& what, long long& out);

    // Inside a patch body or a warp function: values may be symbolic.
    bool in_surface() const { return in_surface_; }
    void set_in_surface(bool on) { in_surface_ = on; }

  private:
    using Frame = std::vector<Value>;

    Value eval(const Expr& e, Frame& frame);
    Value eval_name(const Expr& e, Frame& frame);
    Value eval_unary(const Expr& e, Frame& frame);
    Value eval_binary(const Expr& e, Frame& frame);
    Value arith(Tok op, const Value& a, const Value& b, Loc loc);
    Value compare(Tok op, const Value& a, const Value& b, Loc loc);
    Value eval_call(const Expr& e, Frame& frame);
    Value eval_index(const Expr& e, Frame& frame);
    Value eval_member(const Expr& e, Frame& frame);
    Value eval_block(const Expr& e, Frame& frame);
    Value eval_patch(const Expr& e, Frame& frame);
    void comprehension(const Expr& e, size_t clause, Frame& frame, ListVal& out);
    bool lets(const std::vector<LetStmt>& ls, Frame& frame);

    Value apply(const Value& fn, std::vector<Value>& args, const ArgShape& shape);
    Value call_fn(const Decl& fn, std::vector<Value>& args, const std::vector<int>& param_of_arg,
                  const ArgShape& shape);
    Value call_lambda(const FnVal& fn, std::vector<Value>& args,
                      const std::vector<int>& param_of_arg, const ArgShape& shape);
    // builtins.cpp: `args` are in parameter order (variadic: call order).
    Value call_builtin(int id, std::vector<Value>& args, const std::vector<Loc>& locs, Loc loc);

    void step(Loc loc);

    ir::Graph& graph_;
    Diagnostics& diags_;
    const Options& options_;
    long steps_ = 0;
    int call_depth_ = 0;
    int eval_depth_ = 0;
    bool in_surface_ = false;
    std::vector<const Decl*> active_fns_; // for E0505
    std::vector<const Decl*> evaluating_; // globals being evaluated, for E0309
    std::map<const Decl*, Value> globals_;
    struct Override {
        Value value;
        Loc loc;
    };
    std::map<const Decl*, Override> overrides_;
};

} // namespace shapes::front
