// Derivative rules, one per opcode, each with its math in a comment.
#include "derivative.hpp"

#include <algorithm>

namespace shapes::ir {

NodeId Differentiator::d(NodeId f) {
    if (memo_.size() <= static_cast<size_t>(f)) memo_.resize(static_cast<size_t>(f) + 1, kNoNode);
    if (memo_[f] != kNoNode) return memo_[f];
    // Walk only what f reaches, in increasing handle order.
    std::vector<char> mask = reachable(g_, {f});
    for (NodeId i = 0; i <= f; ++i) {
        if (!mask[i] || memo_[i] != kNoNode) continue;
        NodeId r = rule(i);
        if (memo_.size() <= static_cast<size_t>(i))
            memo_.resize(static_cast<size_t>(i) + 1, kNoNode);
        memo_[i] = r;
    }
    return memo_[f];
}

NodeId Differentiator::rule(NodeId id) {
    // Copy: interning below may grow the arena and move nodes.
    const Node n = g_.node(id);
    Graph& g = g_;
    const NodeId da = n.a == kNoNode ? kNoNode : memo_[n.a];
    const NodeId db = n.b == kNoNode ? kNoNode : memo_[n.b];
    const NodeId a = n.a, b = n.b;
    auto c = [&g](double x) { return g.constant(x); };
    switch (n.op) {
    case Op::Const: // d c = 0
        return c(0.0);
    case Op::Var: // d u_k / d u_var = [k == var]
        return c(n.k == var_ ? 1.0 : 0.0);
    case Op::Add: // d(a + b) = da + db
        return g.add(da, db);
    case Op::Sub: // d(a - b) = da - db
        return g.sub(da, db);
    case Op::Mul: // d(a b) = da b + a db
        return g.add(g.mul(da, b), g.mul(a, db));
    case Op::Div: // d(a / b) = (da - (a/b) db) / b
        return g.div(g.sub(da, g.mul(id, db)), b);
    case Op::Neg: // d(-a) = -da
        return g.neg(da);
    case Op::Sqrt: // d sqrt a = da / (2 sqrt a)
        return g.div(da, g.mul(c(2.0), id));
    case Op::Exp: // d e^a = e^a da
        return g.mul(id, da);
    case Op::Log: // d log a = da / a
        return g.div(da, a);
    case Op::Sin: // d sin a = cos a da
        return g.mul(g.unary(Op::Cos, a), da);
    case Op::Cos: // d cos a = -sin a da
        return g.neg(g.mul(g.unary(Op::Sin, a), da));
    case Op::Tan: // d tan a = (1 + tan^2 a) da
        return g.mul(g.add(c(1.0), g.powi(id, 2)), da);
    case Op::Asin: // d asin a = da / sqrt(1 - a^2)
        return g.div(da, g.unary(Op::Sqrt, g.sub(c(1.0), g.powi(a, 2))));
    case Op::Acos: // d acos a = -da / sqrt(1 - a^2)
        return g.neg(g.div(da, g.unary(Op::Sqrt, g.sub(c(1.0), g.powi(a, 2)))));
    case Op::Atan: // d atan a = da / (1 + a^2)
        return g.div(da, g.add(c(1.0), g.powi(a, 2)));
    case Op::Atan2: // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2), y = a, x = b
        return g.div(g.sub(g.mul(b, da), g.mul(a, db)), g.add(g.powi(a, 2), g.powi(b, 2)));
    case Op::Powi: // d a^k = k a^(k-1) da
        return g.mul(g.mul(c(static_cast<double>(n.k)), g.powi(a, n.k - 1)), da);
    case Op::Pow: // d a^b = a^b (db log a + b da / a)
        return g.mul(id, g.add(g.mul(db, g.unary(Op::Log, a)), g.div(g.mul(b, da), a)));
    }
    return c(0.0);
}

std::vector<char> reachable(const Graph& g, const std::vector<NodeId>& roots) {
    std::vector<char> mask(g.size(), 0);
    NodeId top = -1;
    for (NodeId r : roots) {
        if (r == kNoNode) continue;
        mask[r] = 1;
        top = std::max(top, r);
    }
    for (NodeId i = top; i >= 0; --i) {
        if (!mask[i]) continue;
        const Node& n = g.node(i);
        if (n.a != kNoNode) mask[n.a] = 1;
        if (n.b != kNoNode) mask[n.b] = 1;
    }
    return mask;
}

size_t dag_size(const Graph& g, const std::vector<NodeId>& roots) {
    std::vector<char> mask = reachable(g, roots);
    return static_cast<size_t>(std::count(mask.begin(), mask.end(), 1));
}

double tree_size(const Graph& g, const std::vector<NodeId>& roots) {
    std::vector<char> mask = reachable(g, roots);
    std::vector<double> size(g.size(), 0.0);
    for (size_t i = 0; i < g.size(); ++i) {
        if (!mask[i]) continue;
        const Node& n = g.node(static_cast<NodeId>(i));
        size[i] = 1.0 + (n.a != kNoNode ? size[n.a] : 0.0) + (n.b != kNoNode ? size[n.b] : 0.0);
    }
    double total = 0.0;
    for (NodeId r : roots)
        if (r != kNoNode) total += size[r];
    return total;
}

} // namespace shapes::ir
