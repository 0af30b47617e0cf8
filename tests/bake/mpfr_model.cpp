#include "mpfr_model.hpp"

#include <algorithm>

namespace shapes::test {

MpfrModel::MpfrModel(const std::string& path, const std::string& stdlib_dir) {
    front::Options opt;
    opt.stdlib_dir = stdlib_dir;
    front::Diagnostics diags;
    ok_ = front::compile_file(path, opt, scene_, diags);
    errors_ = diags.render();
    if (!ok_) return;
    plan_ = ir::make_plan(scene_);
    val_.resize(scene_.graph.size());
    for (auto& v : val_) mpfr_init2(&v, kPrec);
    for (int s = 0; s < 2; ++s) {
        programs_[s].resize(scene_.patches.size());
        built_[s].assign(scene_.patches.size(), false);
    }
}

MpfrModel::~MpfrModel() {
    for (auto& v : val_) mpfr_clear(&v);
}

const MpfrModel::Program& MpfrModel::program(int patch, bool second) {
    Program& prog = programs_[second][patch];
    if (built_[second][patch]) return prog;
    const ir::PatchPlan& pp = plan_.patches[patch];
    const ir::Vec3* outs[6] = {&pp.position, &pp.du, &pp.dv, &pp.duu, &pp.duv, &pp.dvv};
    const int n_out = second ? 6 : 3;
    std::vector<char> live(scene_.graph.size(), 0);
    for (int o = 0; o < 18; ++o) prog.outputs[o] = ir::kNoNode;
    for (int o = 0; o < n_out; ++o)
        for (int k = 0; k < 3; ++k) {
            prog.outputs[o * 3 + k] = (*outs[o])[k];
            live[(*outs[o])[k]] = 1;
        }
    for (ir::NodeId i = ir::NodeId(live.size()) - 1; i >= 0; --i) {
        if (!live[i]) continue;
        const ir::Node& n = scene_.graph.node(i);
        if (n.a != ir::kNoNode) live[n.a] = 1;
        if (n.b != ir::kNoNode) live[n.b] = 1;
    }
    for (ir::NodeId i = 0; i < ir::NodeId(live.size()); ++i)
        if (live[i]) prog.nodes.push_back(i);
    built_[second][patch] = true;
    return prog;
}

void MpfrModel::run(const Program& prog, const Real& u, const Real& v) {
    for (ir::NodeId i : prog.nodes) {
        const ir::Node& n = scene_.graph.node(i);
        mpfr_ptr r = &val_[i];
        mpfr_srcptr a = n.a != ir::kNoNode ? &val_[n.a] : nullptr;
        mpfr_srcptr b = n.b != ir::kNoNode ? &val_[n.b] : nullptr;
        switch (n.op) {
        case ir::Op::Const:
            mpfr_set_d(r, n.value, MPFR_RNDN);
            break;
        case ir::Op::Var:
            mpfr_set(r, n.k == 0 ? u.get() : v.get(), MPFR_RNDN);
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
}

void MpfrModel::eval(int patch, const Real& u, const Real& v, bool second, PatchJet& out) {
    const Program& prog = program(patch, second);
    run(prog, u, v);
    R3* outs[6] = {&out.p, &out.du, &out.dv, &out.duu, &out.duv, &out.dvv};
    for (int o = 0; o < (second ? 6 : 3); ++o)
        for (int k = 0; k < 3; ++k)
            mpfr_set((*outs[o])[k].get(), &val_[prog.outputs[o * 3 + k]], MPFR_RNDN);
}

void MpfrModel::pair(int a, int b, const std::array<Real, 4>& u, R3& F,
                     std::array<std::array<Real, 4>, 3>& J,
                     std::array<std::array<std::array<Real, 4>, 4>, 3>* H) {
    PatchJet A, B;
    eval(a, u[0], u[1], H != nullptr, A);
    eval(b, u[2], u[3], H != nullptr, B);
    for (int i = 0; i < 3; ++i) {
        F[i] = A.p[i] - B.p[i];
        J[i][0] = A.du[i];
        J[i][1] = A.dv[i];
        J[i][2] = -B.du[i];
        J[i][3] = -B.dv[i];
        if (!H) continue;
        auto& h = (*H)[i];
        for (auto& row : h)
            for (auto& x : row) x = Real(0.0);
        h[0][0] = A.duu[i];
        h[0][1] = h[1][0] = A.duv[i];
        h[1][1] = A.dvv[i];
        h[2][2] = -B.duu[i];
        h[2][3] = h[3][2] = -B.duv[i];
        h[3][3] = -B.dvv[i];
    }
}

bool MpfrModel::newton(int a, int b, int var, std::array<Real, 4>& u, int max_steps) {
    int dep[3], n = 0;
    for (int j = 0; j < 4; ++j)
        if (j != var) dep[n++] = j;
    Real eps;
    mpfr_set_ui_2exp(eps.get(), 1, -(kPrec - 32), MPFR_RNDN);
    for (int step = 0; step < max_steps; ++step) {
        R3 F;
        std::array<std::array<Real, 4>, 3> J;
        pair(a, b, u, F, J);
        // Cramer's rule on D_{-var} F h = F.
        const auto m = [&](int i, int j) -> const Real& { return J[i][dep[j]]; };
        const Real c00 = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
        const Real c01 = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
        const Real c02 = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
        const Real det = m(0, 0) * c00 + m(0, 1) * c01 + m(0, 2) * c02;
        if (!det.finite() || det.cmp(0.0) == 0) return false;
        const Real h0 = (c00 * F[0] + (m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2)) * F[1] +
                         (m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1)) * F[2]) /
                        det;
        const Real h1 = (c01 * F[0] + (m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0)) * F[1] +
                         (m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2)) * F[2]) /
                        det;
        const Real h2 = (c02 * F[0] + (m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1)) * F[1] +
                         (m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0)) * F[2]) /
                        det;
        const Real* h[3] = {&h0, &h1, &h2};
        bool small = true;
        for (int k = 0; k < 3; ++k) {
            if (!h[k]->finite()) return false;
            u[dep[k]] = u[dep[k]] - *h[k];
            Real scale = abs(u[dep[k]]);
            if (scale.cmp(1.0) < 0) scale = Real(1.0);
            if (mpfr_cmp(abs(*h[k]).get(), (eps * scale).get()) > 0) small = false;
        }
        if (small) return true;
    }
    return false;
}

} // namespace shapes::test
