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

namespace {

// Which input a node is a polynomial in, for Dialect::taylor: -1 a constant,
// -2 not a polynomial of a single input; deg is a bound on its degree, occ
// how often the input occurs in its expression tree (capped at 2). With one
// occurrence the plain interval expression is already the exact range.
struct Poly {
    int var = -2;
    int deg = 0;
    int occ = 0;
};

constexpr int kMaxTaylorDegree = 8;

int same_var(int a, int b) {
    if (a == -2 || b == -2) return -2;
    if (a == -1) return b;
    if (b == -1 || a == b) return a;
    return -2;
}

Poly poly_of(const ir::Node& n, const std::vector<Poly>& p) {
    auto occ = [&] { return std::min(2, p[n.a].occ + p[n.b].occ); };
    switch (n.op) {
    case Op::Const:
        return {-1, 0, 0};
    case Op::Var:
        return {n.k, 1, 1};
    case Op::Add:
    case Op::Sub:
        return {same_var(p[n.a].var, p[n.b].var), std::max(p[n.a].deg, p[n.b].deg), occ()};
    case Op::Mul:
        return {same_var(p[n.a].var, p[n.b].var), p[n.a].deg + p[n.b].deg, occ()};
    case Op::Div:
        if (p[n.b].var == -1) return p[n.a];
        return {};
    case Op::Neg:
        return p[n.a];
    case Op::Powi:
        // k is bounded first: deg * k must not overflow (the language takes
        // exponents up to 2^31 - 1) and pass the degree cap by wrapping.
        if (n.k >= 0 && n.k <= kMaxTaylorDegree && p[n.a].var != -2)
            return {p[n.a].var, p[n.a].deg * n.k, p[n.a].occ};
        return {};
    default:
        return {};
    }
}

} // namespace

int KernelEmitter::emit(std::ostream& os, const std::vector<std::string>& inputs,
                        const std::vector<KernelOutput>& outputs, int indent) {
    inputs_ = &inputs;
    NodeId top = -1;
    for (const KernelOutput& o : outputs) top = std::max(top, o.node);
    const size_t count = static_cast<size_t>(top) + 1;
    // Every node the outputs reach.
    std::vector<char> live(count, 0);
    for (const KernelOutput& o : outputs)
        if (o.node != kNoNode) live[o.node] = 1;
    for (NodeId i = top; i >= 0; --i) {
        if (!live[i]) continue;
        const ir::Node& n = g_.node(i);
        if (n.a != kNoNode) live[n.a] = 1;
        if (n.b != kNoNode) live[n.b] = 1;
    }
    // Dialect::taylor: polynomial nodes of one input in which it occurs more
    // than once, used by a non-polynomial node or an output, are the exits
    // from the Taylor world; the world is everything polynomial below them.
    std::vector<Poly> poly(count);
    std::vector<char> exit(count, 0), in_tw(count, 0);
    std::vector<int> tw_degree(inputs.size(), 0);
    if (!d_.taylor.empty()) {
        for (NodeId i = 0; i <= top; ++i) {
            if (!live[i]) continue;
            poly[i] = poly_of(g_.node(i), poly);
            if (poly[i].deg > kMaxTaylorDegree) poly[i] = Poly{};
        }
        auto taylor = [&](NodeId i) { return poly[i].var >= 0 && poly[i].occ >= 2; };
        for (const KernelOutput& o : outputs)
            if (o.node != kNoNode && taylor(o.node)) exit[o.node] = 1;
        for (NodeId i = 0; i <= top; ++i) {
            if (!live[i] || poly[i].var >= 0) continue;
            const ir::Node& n = g_.node(i);
            for (NodeId c : {n.a, n.b})
                if (c != kNoNode && taylor(c)) exit[c] = 1;
        }
        for (NodeId i = top; i >= 0; --i) {
            if (!live[i] || !(exit[i] || in_tw[i])) continue;
            in_tw[i] = 1;
            const ir::Node& n = g_.node(i);
            tw_degree[static_cast<size_t>(poly[i].var)] =
                std::max(tw_degree[static_cast<size_t>(poly[i].var)], poly[i].deg);
            for (NodeId c : {n.a, n.b})
                if (c != kNoNode && poly[c].var >= 0) in_tw[c] = 1;
        }
    }
    // Use counts in each world. An exit is a leaf of the plain world: it is
    // always named there.
    std::vector<int> uses(count, 0), tuses(count, 0);
    std::vector<char> plain(count, 0);
    for (const KernelOutput& o : outputs) {
        if (o.node == kNoNode) continue;
        plain[o.node] = 1;
        uses[o.node] += 1;
    }
    for (NodeId i = top; i >= 0; --i) {
        const ir::Node& n = g_.node(i);
        // A product chain for Powi repeats its operand, so it counts as a second use.
        const int weight = (n.op == Op::Powi && !d_.powi_call) ? 2 : 1;
        if (plain[i] && !exit[i]) {
            if (n.a != kNoNode) plain[n.a] = 1, uses[n.a] += weight;
            if (n.b != kNoNode) plain[n.b] = 1, uses[n.b] += 1;
        }
        if (in_tw[i]) {
            if (n.a != kNoNode) tuses[n.a] += weight;
            if (n.b != kNoNode) tuses[n.b] += 1;
        }
    }
    name_.assign(count, std::string());
    tname_.assign(count, std::string());
    seed_.assign(inputs.size(), std::string());
    const std::string pad(static_cast<size_t>(indent), ' ');
    int lines = 0;
    int temps = 0;
    for (size_t k = 0; k < inputs.size(); ++k) {
        if (tw_degree[k] == 0) continue;
        seed_[k] = "s_" + inputs[k];
        os << pad << "const " << d_.taylor << "<1> " << seed_[k] << " = " << d_.taylor
           << "<1>::seed(" << inputs[k] << ");\n";
        ++lines;
    }
    for (NodeId i = 0; i <= top; ++i) {
        if (!live[i]) continue;
        const ir::Node& n = g_.node(i);
        if (n.op == Op::Var) {
            name_[i] = inputs.at(static_cast<size_t>(n.k));
            if (in_tw[i]) tname_[i] = seed_.at(static_cast<size_t>(n.k));
            continue;
        }
        if (n.op == Op::Const) continue;
        // A Taylor temporary for a value used twice, counting the range()
        // of an exit as a use (else an exit with one Taylor-world user would
        // be computed twice).
        if (in_tw[i] && tuses[i] + exit[i] >= 2) {
            std::string t = "y" + std::to_string(temps++);
            // The form's degree bound is in its type, derived by the operations.
            os << pad << "const auto " << t << " = " << expr(i, true).text << ";\n";
            tname_[i] = t;
            ++lines;
        }
        if (exit[i]) {
            std::string t = "t" + std::to_string(temps++);
            os << pad << d_.const_decl << " " << t << " = range(" << expr(i, true).text << ");\n";
            name_[i] = t;
            ++lines;
            continue;
        }
        if (!plain[i] || uses[i] < 2) continue;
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

std::string KernelEmitter::operand(NodeId n, int min_prec, bool tw) const {
    Expr e = expr(n, tw);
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

KernelEmitter::Expr KernelEmitter::expr(NodeId id, bool tw) const {
    const std::vector<std::string>& names = tw ? tname_ : name_;
    if (id < static_cast<NodeId>(names.size()) && !names[id].empty()) return {names[id], 4};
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
        return {tw ? seed_.at(static_cast<size_t>(n.k)) : inputs_->at(static_cast<size_t>(n.k)), 4};
    case Op::Add:
        return {operand(n.a, 1, tw) + " + " + operand(n.b, 2, tw), 1};
    case Op::Sub:
        return {operand(n.a, 1, tw) + " - " + operand(n.b, 2, tw), 1};
    case Op::Mul:
        return {operand(n.a, 2, tw) + " * " + operand(n.b, 3, tw), 2};
    case Op::Div:
        return {operand(n.a, 2, tw) + " / " + operand(n.b, 4, tw), 2};
    case Op::Neg:
        return {"-" + operand(n.a, 4, tw), 3};
    case Op::Powi:
        if (d_.powi_call && tw) // a centred form's degree is k times its operand's
            return {d_.intrinsic(n.op) + "<" + std::to_string(n.k) + ">(" + expr(n.a, tw).text +
                        ")",
                    4};
        if (d_.powi_call)
            return {d_.intrinsic(n.op) + "(" + expr(n.a, tw).text + ", " + std::to_string(n.k) +
                        ")",
                    4};
        return powi(operand(n.a, 4, tw), n.k);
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
