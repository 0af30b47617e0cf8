// The shared C-like emitter. See c_like.hpp.
#include "c_like.hpp"

#include <charconv>
#include <cmath>
#include <string>

namespace shapes::back {

using ir::kNoNode;
using ir::NodeId;
using ir::Op;

std::function<std::string(ir::Op)> math_names(std::string prefix, std::string atan2) {
    return [prefix = std::move(prefix), atan2 = std::move(atan2)](Op op) {
        return prefix + (op == Op::Atan2 ? atan2 : std::string(ir::op_info(op).text));
    };
}

std::string safe_name(const Dialect& d, const std::string& name) {
    return d.reserved.count(name) ? name + "_" : name;
}

namespace {
std::string with_point(std::string s) {
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0"; // "n": inf/nan never reach here
    return s;
}
} // namespace

std::string double_literal(double v) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return with_point(std::string(buf, r.ptr));
}

std::string float_literal(double v) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, static_cast<float>(v));
    return with_point(std::string(buf, r.ptr));
}

int KernelEmitter::emit(std::ostream& os, const std::vector<std::string>& inputs,
                        const std::vector<KernelOutput>& outputs, int indent) {
    inputs_ = &inputs;
    NodeId top = -1;
    for (const KernelOutput& o : outputs) top = std::max(top, o.node);
    // Outputs with no node are written as zero.
    std::vector<int> uses(static_cast<size_t>(top) + 1, 0);
    std::vector<char> live(static_cast<size_t>(top) + 1, 0);
    for (const KernelOutput& o : outputs) {
        if (o.node == kNoNode) continue;
        live[o.node] = 1;
        uses[o.node] += 1;
    }
    for (NodeId i = top; i >= 0; --i) {
        if (!live[i]) continue;
        const ir::Node& n = g_.node(i);
        // A product chain for Powi repeats its operand, so it counts as a second use.
        int weight = (n.op == Op::Powi && !d_.powi_call) ? 2 : 1;
        if (n.a != kNoNode) {
            live[n.a] = 1;
            uses[n.a] += weight;
        }
        if (n.b != kNoNode) {
            live[n.b] = 1;
            uses[n.b] += 1;
        }
    }
    name_.assign(static_cast<size_t>(top) + 1, std::string());
    const std::string pad(static_cast<size_t>(indent), ' ');
    int lines = 0;
    int temps = 0;
    for (NodeId i = 0; i <= top; ++i) {
        if (!live[i]) continue;
        const ir::Node& n = g_.node(i);
        if (n.op == Op::Var) {
            name_[i] = inputs.at(static_cast<size_t>(n.k));
            continue;
        }
        if (n.op == Op::Const || uses[i] < 2) continue;
        std::string t = "t" + std::to_string(temps++);
        os << pad << d_.const_decl << " " << t << " = " << expr(i).text << ";\n";
        name_[i] = t;
        ++lines;
    }
    for (const KernelOutput& o : outputs) {
        if (o.node == kNoNode) {
            os << pad << o.lvalue << " = " << d_.literal(0.0) << ";\n";
            ++lines;
            continue;
        }
        std::string rhs = o.negate ? "-" + operand(o.node, 3) : expr(o.node).text;
        if (!o.negate && !name_[o.node].empty()) rhs = name_[o.node];
        os << pad << o.lvalue << " = " << rhs << ";\n";
        ++lines;
    }
    return lines;
}

std::string KernelEmitter::operand(NodeId n, int min_prec) const {
    Expr e = expr(n);
    if (e.prec < min_prec) return "(" + e.text + ")";
    return e.text;
}

KernelEmitter::Expr KernelEmitter::powi(const std::string& base, int k) const {
    int m = k < 0 ? -k : k;
    std::string chain = base;
    for (int i = 1; i < m; ++i) chain += " * " + base;
    if (k > 0) return {chain, m > 1 ? 2 : 4};
    return {d_.literal(1.0) + " / " + (m > 1 ? "(" + chain + ")" : chain), 2};
}

KernelEmitter::Expr KernelEmitter::expr(NodeId id) const {
    if (id < static_cast<NodeId>(name_.size()) && !name_[id].empty()) return {name_[id], 4};
    const ir::Node& n = g_.node(id);
    auto call1 = [&](const char* name) {
        return Expr{std::string(name) + "(" + expr(n.a).text + ")", 4};
    };
    switch (n.op) {
    case Op::Const: {
        if (auto it = params_.find(id); it != params_.end()) return {it->second, 4};
        std::string lit = d_.literal(n.value);
        return {lit, lit[0] == '-' ? 3 : 4};
    }
    case Op::Var:
        return {inputs_->at(static_cast<size_t>(n.k)), 4};
    case Op::Add:
        return {operand(n.a, 1) + " + " + operand(n.b, 2), 1};
    case Op::Sub:
        return {operand(n.a, 1) + " - " + operand(n.b, 2), 1};
    case Op::Mul:
        return {operand(n.a, 2) + " * " + operand(n.b, 3), 2};
    case Op::Div:
        return {operand(n.a, 2) + " / " + operand(n.b, 4), 2};
    case Op::Neg:
        return {"-" + operand(n.a, 4), 3};
    case Op::Powi:
        if (d_.powi_call)
            return {d_.intrinsic(n.op) + "(" + expr(n.a).text + ", " + std::to_string(n.k) + ")",
                    4};
        return powi(operand(n.a, 4), n.k);
    case Op::Sqrt:
    case Op::Exp:
    case Op::Log:
    case Op::Sin:
    case Op::Cos:
    case Op::Tan:
    case Op::Asin:
    case Op::Acos:
    case Op::Atan:
        return call1(d_.intrinsic(n.op).c_str());
    case Op::Atan2:
    case Op::Pow:
        return {d_.intrinsic(n.op) + "(" + expr(n.a).text + ", " + expr(n.b).text + ")", 4};
    }
    return {"?", 4};
}

} // namespace shapes::back
