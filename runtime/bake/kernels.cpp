// The pair functions of bake::Kernels, from the patches' kernels. They
// compute what the generated headers' pair_F, pair_FJ and pair_D2 compute,
// with the same operations in the same order, so the bits are the same.
#include "internal.hpp"

namespace shapes::bake {

void Kernels::patch_eval_iv(int p, const Interval& u, const Interval& v, Interval P[3]) const {
    patch[size_t(p)].eval_iv(u, v, P);
}

void Kernels::patch_ed1_iv(int p, const Interval& u, const Interval& v, Interval P[3],
                           Interval Pu[3], Interval Pv[3]) const {
    patch[size_t(p)].ed1_iv(u, v, P, Pu, Pv);
}

void Kernels::pair_F_iv(int k, const Interval u[4], Interval F[3]) const {
    RoundingGuard rounding;
    Interval A[3], B[3];
    patch[size_t(ab[size_t(k)][0])].eval_iv(u[0], u[1], A);
    patch[size_t(ab[size_t(k)][1])].eval_iv(u[2], u[3], B);
    for (int i = 0; i < 3; ++i) F[i] = A[i] - B[i];
}

void Kernels::pair_FJ_iv(int k, const Interval u[4], Interval F[3], Interval J[3][4]) const {
    RoundingGuard rounding;
    Interval A[3], B[3], Au[3], Av[3], Bu[3], Bv[3];
    patch[size_t(ab[size_t(k)][0])].ed1_iv(u[0], u[1], A, Au, Av);
    patch[size_t(ab[size_t(k)][1])].ed1_iv(u[2], u[3], B, Bu, Bv);
    detail::compose_FJ(A, Au, Av, B, Bu, Bv, F, J);
}

void Kernels::pair_D2_iv(int k, const Interval u[4], Interval H[3][4][4]) const {
    Interval Auu[3], Auv[3], Avv[3], Buu[3], Buv[3], Bvv[3];
    patch[size_t(ab[size_t(k)][0])].d2_iv(u[0], u[1], Auu, Auv, Avv);
    patch[size_t(ab[size_t(k)][1])].d2_iv(u[2], u[3], Buu, Buv, Bvv);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 4; ++j)
            for (int l = 0; l < 4; ++l) H[i][j][l] = Interval(0.0);
        H[i][0][0] = Auu[i];
        H[i][0][1] = H[i][1][0] = Auv[i];
        H[i][1][1] = Avv[i];
        H[i][2][2] = -Buu[i];
        H[i][2][3] = H[i][3][2] = -Buv[i];
        H[i][3][3] = -Bvv[i];
    }
}

void Kernels::pair_FJ(int k, const double u[4], double F[3], double J[3][4]) const {
    double A[3], B[3], Au[3], Av[3], Bu[3], Bv[3];
    const PatchKernels& a = patch[size_t(ab[size_t(k)][0])];
    const PatchKernels& b = patch[size_t(ab[size_t(k)][1])];
    a.eval(u[0], u[1], A);
    a.d1(u[0], u[1], Au, Av);
    b.eval(u[2], u[3], B);
    b.d1(u[2], u[3], Bu, Bv);
    detail::compose_FJ(A, Au, Av, B, Bu, Bv, F, J);
}

void Kernels::patch_eval(int p, double u, double v, double P[3]) const {
    patch[size_t(p)].eval(u, v, P);
}

int Kernels::missing() const {
    for (const std::array<int, 2>& pair : ab)
        for (int p : pair) {
            if (p < 0 || size_t(p) >= patch.size()) return p;
            const PatchKernels& q = patch[size_t(p)];
            if (!q.eval_iv || !q.ed1_iv || !q.d2_iv || !q.eval || !q.d1) return p;
        }
    return -1;
}

} // namespace shapes::bake
