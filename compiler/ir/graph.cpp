// Construction, simplification and constant folding of the expression graph.
// See graph.hpp for the invariants this file maintains.
#include "graph.hpp"

#include <bit>
#include <cassert>
#include <cmath>
#include <utility>

namespace shapes::ir {

namespace {
const OpInfo kOpInfo[] = {
#define OP(name, arity, text, meaning) {#name, arity, text, meaning},
#include "ops.def"
};
} // namespace

const OpInfo& op_info(Op op) {
    return kOpInfo[static_cast<int>(op)];
}

size_t Graph::KeyHash::operator()(const Key& key) const {
    uint64_t h = static_cast<uint64_t>(key.op);
    auto mix = [&h](uint64_t x) { h = (h ^ x) * 0x100000001b3ull + (h >> 29); };
    mix(static_cast<uint32_t>(key.a));
    mix(static_cast<uint32_t>(key.b));
    mix(key.bits);
    mix(static_cast<uint32_t>(key.k));
    return static_cast<size_t>(h);
}

Graph::Graph() = default;

double eval_op(Op op, double a, double b, int32_t k) {
    switch (op) {
    case Op::Const:
    case Op::Var:
        return a;
    case Op::Add:
        return a + b;
    case Op::Sub:
        return a - b;
    case Op::Mul:
        return a * b;
    case Op::Div:
        return a / b;
    case Op::Neg:
        return -a;
    case Op::Sqrt:
        return std::sqrt(a);
    case Op::Exp:
        return std::exp(a);
    case Op::Log:
        return std::log(a);
    case Op::Sin:
        return std::sin(a);
    case Op::Cos:
        return std::cos(a);
    case Op::Tan:
        return std::tan(a);
    case Op::Asin:
        return std::asin(a);
    case Op::Acos:
        return std::acos(a);
    case Op::Atan:
        return std::atan(a);
    case Op::Atan2:
        return std::atan2(a, b);
    case Op::Powi: {
        // Square-and-multiply, as the backends emit it.
        double base = k < 0 ? 1.0 / a : a;
        uint32_t n =
            k < 0 ? static_cast<uint32_t>(-static_cast<int64_t>(k)) : static_cast<uint32_t>(k);
        double r = 1.0;
        while (n) {
            if (n & 1u) r *= base;
            base *= base;
            n >>= 1u;
        }
        return r;
    }
    case Op::Pow:
        return std::pow(a, b);
    }
    return a;
}

NodeId Graph::intern(const Node& n) {
    Key key{n.op, n.a, n.b, std::bit_cast<uint64_t>(n.value), n.k};
    auto it = table_.find(key);
    if (it != table_.end()) return it->second;
    NodeId id = static_cast<NodeId>(nodes_.size());
    nodes_.push_back(n);
    uint8_t hv = n.op == Op::Var;
    if (n.a != kNoNode) hv |= has_var_[static_cast<size_t>(n.a)];
    if (n.b != kNoNode) hv |= has_var_[static_cast<size_t>(n.b)];
    has_var_.push_back(hv);
    table_.emplace(key, id);
    return id;
}

NodeId Graph::make(Op op, NodeId a, NodeId b, double value, int32_t k) {
    const int arity = op_info(op).arity;
    assert((arity >= 1) == (a != kNoNode) && (arity == 2) == (b != kNoNode));
    assert(a < static_cast<NodeId>(nodes_.size()) && b < static_cast<NodeId>(nodes_.size()));
    (void)arity;
    return simplify(op, a, b, value, k);
}

// c1 x + c2 x = (c1 + c2) x and c1 x - c2 x = (c1 - c2) x for constants c1,
// c2 (x alone counts as 1 x), so that a rotation about an axis leaves the
// axis coordinate as one product instead of a sum that only rounds to it.
NodeId Graph::collect_terms(NodeId a, NodeId b, double sign) {
    auto split = [this](NodeId n, double& c, NodeId& x) {
        const Node& m = node(n);
        if (m.op == Op::Mul && is_const(m.a) && !is_const(m.b)) {
            c = const_value(m.a);
            x = m.b;
        } else if (!is_const(n)) {
            c = 1.0;
            x = n;
        } else {
            return false;
        }
        return true;
    };
    double ca, cb;
    NodeId xa, xb;
    if (!split(a, ca, xa) || !split(b, cb, xb) || xa != xb) return kNoNode;
    return mul(constant(sign > 0 ? ca + cb : ca - cb), xa);
}

NodeId Graph::simplify(Op op, NodeId a, NodeId b, double value, int32_t k) {
    if (op == Op::Const) return intern(Node{op, kNoNode, kNoNode, value, 0});
    if (op == Op::Var) return intern(Node{op, kNoNode, kNoNode, 0.0, k});

    // Constant folding: only when every operand is a Const and the result is
    // finite, so a domain error stays visible as an unfolded node.
    const int arity = op_info(op).arity;
    if (is_const(a) && (arity == 1 || is_const(b))) {
        double r = eval_op(op, const_value(a), arity == 2 ? const_value(b) : 0.0, k);
        if (std::isfinite(r)) return constant(r);
    }
    auto zero = [&](NodeId x) { return is_const(x) && const_value(x) == 0.0; };
    switch (op) {
    case Op::Const:
    case Op::Var:
        break;
    case Op::Add:
        if (zero(a)) return b;
        if (zero(b)) return a;
        if (node(b).op == Op::Neg) return sub(a, node(b).a); // a + -c = a - c
        if (node(a).op == Op::Neg) return sub(b, node(a).a); // -c + b = b - c
        if (NodeId f = collect_terms(a, b, +1.0); f != kNoNode) return f;
        if (a > b) std::swap(a, b);
        // Constants last, so x + c has one form whatever was built first.
        if (is_const(a) && !is_const(b)) std::swap(a, b);
        break;
    case Op::Sub:
        if (zero(b)) return a;
        if (zero(a)) return neg(b);
        if (a == b) return constant(0.0);
        if (node(b).op == Op::Neg) return add(a, node(b).a); // a - -c = a + c
        if (NodeId f = collect_terms(a, b, -1.0); f != kNoNode) return f;
        break;
    case Op::Mul:
        if (zero(a) || zero(b)) return constant(0.0); // surfaces are finite: 0*x = 0
        if (is_const(a, 1.0)) return b;
        if (is_const(b, 1.0)) return a;
        if (is_const(a, -1.0)) return neg(b);
        if (is_const(b, -1.0)) return neg(a);
        if (a == b) return powi(a, 2);
        if (node(a).op == Op::Neg && node(b).op == Op::Neg) return mul(node(a).a, node(b).a);
        if (node(a).op == Op::Neg) return neg(mul(node(a).a, b));
        if (node(b).op == Op::Neg) return neg(mul(a, node(b).a));
        if (a > b) std::swap(a, b);
        // Constants first, so c*x and x*c are one node.
        if (is_const(b) && !is_const(a)) std::swap(a, b);
        // c1 (c2 x) = (c1 c2) x
        if (is_const(a) && node(b).op == Op::Mul && is_const(node(b).a))
            return mul(constant(const_value(a) * const_value(node(b).a)), node(b).b);
        break;
    case Op::Div:
        if (is_const(b, 1.0)) return a;
        if (is_const(b, -1.0)) return neg(a);
        if (zero(a) && !zero(b)) return constant(0.0);
        if (a == b && !zero(a)) return constant(1.0); // b != 0 is the op's domain
        if (node(a).op == Op::Neg) return neg(div(node(a).a, b));
        break;
    case Op::Neg:
        if (node(a).op == Op::Neg) return node(a).a;
        if (node(a).op == Op::Sub) return sub(node(a).b, node(a).a);
        break;
    case Op::Powi:
        if (k == 0) return constant(1.0);
        if (k == 1) return a;
        if (node(a).op == Op::Powi) {
            int64_t kk = static_cast<int64_t>(k) * node(a).k;
            if (kk >= INT32_MIN && kk <= INT32_MAX)
                return powi(node(a).a, static_cast<int32_t>(kk));
        }
        break;
    case Op::Pow:
        if (is_const(b)) {
            double e = const_value(b);
            if (e == 0.0) return constant(1.0);
            if (e == 1.0) return a;
            // Integer exponents are exact products, valid for every a.
            if (e == std::trunc(e) && std::fabs(e) <= 64) return powi(a, static_cast<int32_t>(e));
        }
        break;
    case Op::Sqrt:
    case Op::Exp:
    case Op::Log:
    case Op::Sin:
    case Op::Cos:
    case Op::Tan:
    case Op::Asin:
    case Op::Acos:
    case Op::Atan:
    case Op::Atan2:
        break;
    }
    return intern(Node{op, a, b, 0.0, op == Op::Powi ? k : 0});
}

std::vector<double> evaluate(const Graph& g, const std::vector<double>& vars, NodeId upto) {
    std::vector<double> v(static_cast<size_t>(upto) + 1);
    for (NodeId i = 0; i <= upto; ++i) {
        const Node& n = g.node(i);
        if (n.op == Op::Const)
            v[i] = n.value;
        else if (n.op == Op::Var)
            v[i] = static_cast<size_t>(n.k) < vars.size() ? vars[n.k] : 0.0;
        else
            v[i] = eval_op(n.op, v[n.a], n.b == kNoNode ? 0.0 : v[n.b], n.k);
    }
    return v;
}

} // namespace shapes::ir
