// The SSA expression graph: an arena of immutable scalar nodes with integer
// handles. Invariants:
//  - operands always have smaller handles than their users, so arena order is
//    a topological order and every pass is a plain loop;
//  - nodes are hash-consed: make() returns the existing node for an equal key,
//    so common subexpressions are shared; Const literals are keyed by their bit
//    pattern (0.0 and -0.0 are distinct nodes; NaN and infinities are never
//    folded into a Const: the fold is skipped and the node kept symbolic);
//  - constructors simplify (x*1 -> x, 0*x -> 0, x-x -> 0, neg neg x -> x) and
//    fold constants in round-to-nearest double; commutative operands are
//    ordered by handle so a+b and b+a are one node.
// The graph is scalar: vec2/vec3 exist only in the front end, which lowers
// them componentwise.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace shapes::ir {

enum class Op : uint8_t {
#define OP(name, arity, text, meaning) name,
#include "ops.def"
};

struct OpInfo {
    const char* name;
    int arity;
    const char* text;
    const char* meaning;
};
const OpInfo& op_info(Op op);

// A handle into the graph's arena. -1 is "no node".
using NodeId = int32_t;
constexpr NodeId kNoNode = -1;

struct Node {
    Op op;
    NodeId a = kNoNode;
    NodeId b = kNoNode;
    double value = 0.0; // Const
    int32_t k = 0;      // Var index, Powi exponent
};

class Graph {
  public:
    Graph();

    // The one constructor: simplifies, folds and interns.
    NodeId make(Op op, NodeId a = kNoNode, NodeId b = kNoNode, double value = 0.0, int32_t k = 0);

    NodeId constant(double v) { return make(Op::Const, kNoNode, kNoNode, v); }
    NodeId var(int index) { return make(Op::Var, kNoNode, kNoNode, 0.0, index); }
    NodeId add(NodeId a, NodeId b) { return make(Op::Add, a, b); }
    NodeId sub(NodeId a, NodeId b) { return make(Op::Sub, a, b); }
    NodeId mul(NodeId a, NodeId b) { return make(Op::Mul, a, b); }
    NodeId div(NodeId a, NodeId b) { return make(Op::Div, a, b); }
    NodeId neg(NodeId a) { return make(Op::Neg, a); }
    NodeId unary(Op op, NodeId a) { return make(op, a); }
    NodeId powi(NodeId a, int32_t k) { return make(Op::Powi, a, kNoNode, 0.0, k); }

    const Node& node(NodeId id) const { return nodes_[static_cast<size_t>(id)]; }
    size_t size() const { return nodes_.size(); }
    bool is_const(NodeId id) const { return node(id).op == Op::Const; }
    bool is_const(NodeId id, double v) const { return is_const(id) && node(id).value == v; }
    double const_value(NodeId id) const { return node(id).value; }
    // True if the node depends on no Var (it may still be unfolded, e.g. sqrt(-1)).
    bool depends_on_var(NodeId id) const { return has_var_[static_cast<size_t>(id)] != 0; }

  private:
    NodeId intern(const Node& n);
    NodeId simplify(Op op, NodeId a, NodeId b, double value, int32_t k);
    NodeId collect_terms(NodeId a, NodeId b, double sign);

    struct Key {
        Op op;
        NodeId a, b;
        uint64_t bits;
        int32_t k;
        bool operator==(const Key&) const = default;
    };
    struct KeyHash {
        size_t operator()(const Key& key) const;
    };
    std::vector<Node> nodes_;
    std::vector<uint8_t> has_var_;
    std::unordered_map<Key, NodeId, KeyHash> table_;
};

// Evaluates one op on doubles (round to nearest). Shared by the constant folder
// and by tests that interpret the graph.
double eval_op(Op op, double a, double b, int32_t k);

// Interprets the graph at a point: vars[k] is the value of Var k. Returns the
// value of every node up to and including `upto`.
std::vector<double> evaluate(const Graph& g, const std::vector<double>& vars, NodeId upto);

} // namespace shapes::ir
