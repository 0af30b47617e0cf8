// Test support for the bake tests: a scene compiled in-process (front end +
// needs analysis) and its patches evaluated in MPFR straight from the
// compiler's expression graph, so the reference is independent of the
// generated C++ under test. Unlike tests/support/mpfr_graph.hpp (double
// inputs, central-difference derivatives) the inputs here are MPFR numbers
// and the derivatives are the plan's symbolic derivative nodes, evaluated
// exactly: that is what a high-precision Newton refinement needs, and what
// an exact containment test of interval Jacobians and Hessians compares with.
//
// Precision: kPrec bits, far more than the double results under test; the
// graph evaluated at kPrec bits differs from the real-number function by
// ~2^-kPrec relative, so "inside an interval" is decided exactly except for
// values within that of an endpoint (no test here is that close).
#pragma once

#include <mpfr.h>

#include <array>
#include <string>
#include <vector>

#include "front/frontend.hpp"
#include "ir/plan.hpp"

namespace shapes::test {

inline constexpr mpfr_prec_t kPrec = 192;

// An MPFR number with value semantics (only what the tests need).
class Real {
  public:
    Real() {
        mpfr_init2(x_, kPrec);
        mpfr_set_zero(x_, 1);
    }
    Real(double d) {
        mpfr_init2(x_, kPrec);
        mpfr_set_d(x_, d, MPFR_RNDN);
    }
    Real(const Real& o) {
        mpfr_init2(x_, kPrec);
        mpfr_set(x_, o.x_, MPFR_RNDN);
    }
    Real& operator=(const Real& o) {
        mpfr_set(x_, o.x_, MPFR_RNDN);
        return *this;
    }
    ~Real() { mpfr_clear(x_); }
    mpfr_ptr get() { return x_; }
    mpfr_srcptr get() const { return x_; }
    double to_double() const { return mpfr_get_d(x_, MPFR_RNDN); }
    long double to_ld() const { return mpfr_get_ld(x_, MPFR_RNDN); }
    friend Real operator+(const Real& a, const Real& b) {
        Real r;
        mpfr_add(r.x_, a.x_, b.x_, MPFR_RNDN);
        return r;
    }
    friend Real operator-(const Real& a, const Real& b) {
        Real r;
        mpfr_sub(r.x_, a.x_, b.x_, MPFR_RNDN);
        return r;
    }
    friend Real operator*(const Real& a, const Real& b) {
        Real r;
        mpfr_mul(r.x_, a.x_, b.x_, MPFR_RNDN);
        return r;
    }
    friend Real operator/(const Real& a, const Real& b) {
        Real r;
        mpfr_div(r.x_, a.x_, b.x_, MPFR_RNDN);
        return r;
    }
    friend Real operator-(const Real& a) {
        Real r;
        mpfr_neg(r.x_, a.x_, MPFR_RNDN);
        return r;
    }
    friend Real abs(const Real& a) {
        Real r;
        mpfr_abs(r.x_, a.x_, MPFR_RNDN);
        return r;
    }
    // Exact comparison with a double.
    int cmp(double d) const { return mpfr_cmp_d(x_, d); }
    bool finite() const { return mpfr_number_p(x_) != 0; }

  private:
    mpfr_t x_;
};

using R3 = std::array<Real, 3>;

// The first (and, on request, second) derivatives of one patch at a point.
struct PatchJet {
    R3 p, du, dv;
    R3 duu, duv, dvv; // only when asked for
};

// A scene compiled in-process, its patches evaluable in MPFR.
class MpfrModel {
  public:
    // Compiles `path` with the stdlib at `stdlib_dir`; ok() false (and
    // errors() says why) when the front end fails.
    MpfrModel(const std::string& path, const std::string& stdlib_dir);
    MpfrModel(const MpfrModel&) = delete;
    MpfrModel& operator=(const MpfrModel&) = delete;
    ~MpfrModel();

    bool ok() const { return ok_; }
    const std::string& errors() const { return errors_; }
    const ir::Scene& scene() const { return scene_; }
    const ir::Plan& plan() const { return plan_; }

    // The patch at (u, v): position and first derivatives, plus the second
    // derivatives when `second` (the patch must take part in a CSG pair).
    void eval(int patch, const Real& u, const Real& v, bool second, PatchJet& out);

    // F(u) = f_a(u0, u1) - f_b(u2, u3) of the pair (a, b), its Jacobian
    // J[i][j] = dF_i/du_j and, when H is given, its second derivatives
    // H[i][j][l] (the blocks that mix the two patches are zero).
    void pair(int a, int b, const std::array<Real, 4>& u, R3& F,
              std::array<std::array<Real, 4>, 3>& J,
              std::array<std::array<std::array<Real, 4>, 4>, 3>* H = nullptr);

    // Newton on F(u) = 0 with u[var] held fixed, from u, in MPFR: at most
    // max_steps steps, stopping when the step is below 2^-(kPrec - 32)
    // relative. Returns false if it did not get there (or the system went
    // singular); u holds the last iterate either way.
    bool newton(int a, int b, int var, std::array<Real, 4>& u, int max_steps = 40);

  private:
    struct Program {
        std::vector<ir::NodeId> nodes; // live nodes, ascending (a topological order)
        std::array<ir::NodeId, 18> outputs{};
    };
    const Program& program(int patch, bool second);
    void run(const Program& prog, const Real& u, const Real& v);

    bool ok_ = false;
    std::string errors_;
    ir::Scene scene_;
    ir::Plan plan_;
    std::vector<Program> programs_[2]; // [second][patch], built on first use
    std::vector<bool> built_[2];
    std::vector<__mpfr_struct> val_; // one per graph node
};

} // namespace shapes::test
