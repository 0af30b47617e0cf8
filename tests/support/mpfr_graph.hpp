// Test support: evaluates the expression graph in MPFR at high precision, the
// reference that generated double code and its derivatives are checked
// against. Derivatives come from central differences at this precision (step
// 1e-30 at 320 bits: truncation error ~1e-60, rounding error ~1e-66), so they
// test the compiler's symbolic derivative rules, not merely its emission.
#pragma once

#include "ir/graph.hpp"

#include <mpfr.h>

#include <array>
#include <vector>

namespace shapes::test {

class MpfrGraph {
  public:
    static constexpr mpfr_prec_t kPrec = 320;
    explicit MpfrGraph(const ir::Graph& g) : g_(g) {}

    // Value of `node` at (u, v) = vars, rounded to double.
    double value(ir::NodeId node, double u, double v) {
        mpfr_t r;
        mpfr_init2(r, kPrec);
        eval(node, u, 0.0, v, 0.0, r);
        double d = mpfr_get_d(r, MPFR_RNDN);
        mpfr_clear(r);
        return d;
    }
    // d node / d var (var 0 = u, 1 = v) at (u, v), by a high-precision central difference.
    double d1(ir::NodeId node, int var, double u, double v) {
        mpfr_t a, b, h;
        mpfr_inits2(kPrec, a, b, h, (mpfr_ptr)0);
        mpfr_set_str(h, "1e-30", 10, MPFR_RNDN);
        double s = 1e-30;
        eval(node, u, var == 0 ? s : 0.0, v, var == 1 ? s : 0.0, a);
        eval(node, u, var == 0 ? -s : 0.0, v, var == 1 ? -s : 0.0, b);
        mpfr_sub(a, a, b, MPFR_RNDN);
        mpfr_div_d(a, a, 2 * s, MPFR_RNDN);
        double d = mpfr_get_d(a, MPFR_RNDN);
        mpfr_clears(a, b, h, (mpfr_ptr)0);
        return d;
    }
    // d2 node / d var_i d var_j at (u, v), central differences with step 1e-20.
    double d2(ir::NodeId node, int vi, int vj, double u, double v) {
        const double s = 1e-20;
        mpfr_t acc, t;
        mpfr_inits2(kPrec, acc, t, (mpfr_ptr)0);
        mpfr_set_zero(acc, 1);
        for (int si : {1, -1})
            for (int sj : {1, -1}) {
                double du = (vi == 0 ? si * s : 0.0) + (vj == 0 ? sj * s : 0.0);
                double dv = (vi == 1 ? si * s : 0.0) + (vj == 1 ? sj * s : 0.0);
                eval(node, u, du, v, dv, t);
                if (si * sj > 0)
                    mpfr_add(acc, acc, t, MPFR_RNDN);
                else
                    mpfr_sub(acc, acc, t, MPFR_RNDN);
            }
        mpfr_div_d(acc, acc, 4 * s * s, MPFR_RNDN);
        double d = mpfr_get_d(acc, MPFR_RNDN);
        mpfr_clears(acc, t, (mpfr_ptr)0);
        return d;
    }
    // Exact comparison of the high-precision value with double bounds.
    bool within(ir::NodeId node, double u, double v, double lo, double hi) {
        mpfr_t r;
        mpfr_init2(r, kPrec);
        eval(node, u, 0.0, v, 0.0, r);
        bool ok = mpfr_cmp_d(r, lo) >= 0 && mpfr_cmp_d(r, hi) <= 0;
        mpfr_clear(r);
        return ok;
    }

  private:
    // Evaluates at (u + du, v + dv) with the sums formed exactly in MPFR.
    void eval(ir::NodeId top, double u, double du, double v, double dv, mpfr_t out) {
        std::vector<char> live(static_cast<size_t>(top) + 1, 0);
        live[top] = 1;
        for (ir::NodeId i = top; i >= 0; --i) {
            if (!live[i]) continue;
            const ir::Node& n = g_.node(i);
            if (n.a != ir::kNoNode) live[n.a] = 1;
            if (n.b != ir::kNoNode) live[n.b] = 1;
        }
        std::vector<__mpfr_struct> val(static_cast<size_t>(top) + 1);
        for (ir::NodeId i = 0; i <= top; ++i)
            if (live[i]) mpfr_init2(&val[i], kPrec);
        for (ir::NodeId i = 0; i <= top; ++i) {
            if (!live[i]) continue;
            const ir::Node& n = g_.node(i);
            mpfr_ptr r = &val[i];
            mpfr_srcptr a = n.a != ir::kNoNode ? &val[n.a] : nullptr;
            mpfr_srcptr b = n.b != ir::kNoNode ? &val[n.b] : nullptr;
            switch (n.op) {
            case ir::Op::Const:
                mpfr_set_d(r, n.value, MPFR_RNDN);
                break;
            case ir::Op::Var:
                mpfr_set_d(r, n.k == 0 ? u : v, MPFR_RNDN);
                mpfr_add_d(r, r, n.k == 0 ? du : dv, MPFR_RNDN);
                break;
            case ir::Op::Add:
                mpfr_add(r, a, b, MPFR_RNDN);
                break;
            case ir::Op::Sub:
                mpfr_sub(r, a, b, MPFR_RNDN);
                break;
            case ir::Op::Mul:
                mpfr_mul(r, a, b, MPFR_RNDN);
                break;
            case ir::Op::Div:
                mpfr_div(r, a, b, MPFR_RNDN);
                break;
            case ir::Op::Neg:
                mpfr_neg(r, a, MPFR_RNDN);
                break;
            case ir::Op::Sqrt:
                mpfr_sqrt(r, a, MPFR_RNDN);
                break;
            case ir::Op::Exp:
                mpfr_exp(r, a, MPFR_RNDN);
                break;
            case ir::Op::Log:
                mpfr_log(r, a, MPFR_RNDN);
                break;
            case ir::Op::Sin:
                mpfr_sin(r, a, MPFR_RNDN);
                break;
            case ir::Op::Cos:
                mpfr_cos(r, a, MPFR_RNDN);
                break;
            case ir::Op::Tan:
                mpfr_tan(r, a, MPFR_RNDN);
                break;
            case ir::Op::Asin:
                mpfr_asin(r, a, MPFR_RNDN);
                break;
            case ir::Op::Acos:
                mpfr_acos(r, a, MPFR_RNDN);
                break;
            case ir::Op::Atan:
                mpfr_atan(r, a, MPFR_RNDN);
                break;
            case ir::Op::Atan2:
                mpfr_atan2(r, a, b, MPFR_RNDN);
                break;
            case ir::Op::Powi:
                mpfr_pow_si(r, a, n.k, MPFR_RNDN);
                break;
            case ir::Op::Pow:
                mpfr_pow(r, a, b, MPFR_RNDN);
                break;
            }
        }
        mpfr_set(out, &val[top], MPFR_RNDN);
        for (ir::NodeId i = 0; i <= top; ++i)
            if (live[i]) mpfr_clear(&val[i]);
    }
    const ir::Graph& g_;
};

} // namespace shapes::test
