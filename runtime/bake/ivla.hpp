// Small interval linear algebra for the bake: 3-vectors and 3x3 matrices of
// intervals, the point inverse of a midpoint matrix (a preconditioner) and
// the regularity test everything certified in the bake rests on.
//
// Every function that rounds expects a live RoundingGuard (FE_UPWARD), as in
// shapes/interval.hpp: upper bounds are plain operations, lower bounds are
// negated ones. The preconditioner is any point matrix, computed in whatever
// rounding: soundness never depends on its accuracy, only the speed of the
// proofs does.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "shapes/interval.hpp"

namespace shapes::bake::detail {

using Vec3 = std::array<Interval, 3>;
using Mat3 = std::array<std::array<Interval, 3>, 3>;
using PMat3 = std::array<std::array<double, 3>, 3>;

inline bool excludes_zero(Interval x) {
    return !is_nan(x) && (x.lo > 0.0 || x.hi < 0.0);
}
inline bool finite(Interval x) {
    return std::isfinite(x.lo) && std::isfinite(x.hi);
}

// The 3x3 matrix of the Jacobian J (3x4) without column `skip`.
inline Mat3 drop_column(const Interval J[3][4], int skip) {
    Mat3 A;
    for (int i = 0; i < 3; ++i)
        for (int j = 0, c = 0; j < 4; ++j)
            if (j != skip) A[i][c++] = J[i][j];
    return A;
}

// Inverse of the midpoint matrix; false when it is (numerically) singular.
// Rounding does not matter here.
inline bool mid_inverse(const Mat3& A, PMat3& C) {
    PMat3 m;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) m[i][j] = mid(A[i][j]);
    const double c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    const double c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    const double c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    const double det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det)) return false;
    const double r = 1.0 / det;
    C[0][0] = c00 * r;
    C[1][0] = c01 * r;
    C[2][0] = c02 * r;
    C[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * r;
    C[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * r;
    C[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * r;
    C[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * r;
    C[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * r;
    C[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * r;
    for (auto& row : C)
        for (double v : row)
            if (!std::isfinite(v)) return false;
    return true;
}

// C * v for a point matrix and an interval vector.
inline Vec3 mul(const PMat3& C, const Vec3& v) {
    Vec3 r;
    for (int i = 0; i < 3; ++i)
        r[i] = Interval(C[i][0]) * v[0] + Interval(C[i][1]) * v[1] + Interval(C[i][2]) * v[2];
    return r;
}
inline Vec3 mul(const Mat3& E, const Vec3& v) {
    Vec3 r;
    for (int i = 0; i < 3; ++i) r[i] = E[i][0] * v[0] + E[i][1] * v[1] + E[i][2] * v[2];
    return r;
}

// E = I - C A: encloses I - C A' for every A' in A.
inline Mat3 residual_matrix(const PMat3& C, const Mat3& A) {
    Mat3 E;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            Interval s = Interval(C[i][0]) * A[0][j] + Interval(C[i][1]) * A[1][j] +
                         Interval(C[i][2]) * A[2][j];
            E[i][j] = Interval(i == j ? 1.0 : 0.0) - s;
        }
    return E;
}

// Upper bounds of infinity norms (max row sum), rounding up.
inline double norm_inf(const Mat3& E) {
    double n = 0;
    for (const auto& row : E) {
        const double s = mag(row[0]) + mag(row[1]) + mag(row[2]);
        if (!(s <= n)) n = s; // NaN propagates as "not bounded"
    }
    return n;
}
inline double norm_inf(const PMat3& C) {
    double n = 0;
    for (const auto& row : C)
        n = std::fmax(n, std::fabs(row[0]) + std::fabs(row[1]) + std::fabs(row[2]));
    return n;
}
inline double norm_inf(const Vec3& v) {
    const double n = std::fmax(std::fmax(mag(v[0]), mag(v[1])), mag(v[2]));
    return std::isnan(mag(v[0]) + mag(v[1]) + mag(v[2])) ? std::nan("") : n;
}

// Regularity of an interval matrix: with C = mid(A)^-1 and E = I - C A, if
// ||E|| < 1 then every C A' is invertible (Neumann series), so every A' in A
// is, and ||A'^-1|| <= ||C|| / (1 - ||E||). This implies the paper's
// condition 0 not in Det(A) (every matrix of the box is regular) and is much
// sharper than expanding the determinant in intervals, whose dependency
// overestimation rejects boxes that are regular.
struct Regularity {
    bool regular = false;
    bool inverted = false; // mid(A) was invertible: C and E are set
    PMat3 C{};
    Mat3 E{};
    double e = 1;        // ||E|| (upper bound)
    double inv_norm = 0; // upper bound of ||A'^-1|| over A' in A
};
inline Regularity regularity(const Mat3& A) {
    Regularity r;
    if (!mid_inverse(A, r.C)) return r;
    r.inverted = true;
    r.E = residual_matrix(r.C, A);
    r.e = norm_inf(r.E);
    if (!(r.e < 1.0)) return r;
    const double one_minus_e = -(r.e - 1.0);  // rounded down
    r.inv_norm = norm_inf(r.C) / one_minus_e; // rounded up
    r.regular = std::isfinite(r.inv_norm);
    return r;
}

// The column scales that equilibrate A: s_j = 2^-k with 2^k <= max_i
// |mid A_ij| < 2^(k+1), so that A S has columns of magnitude about 1; 1 for
// a column that is zero or not finite at its midpoint.
inline std::array<double, 3> column_scales(const Mat3& A) {
    std::array<double, 3> s{1, 1, 1};
    for (int j = 0; j < 3; ++j) {
        double m = 0;
        for (int i = 0; i < 3; ++i) m = std::fmax(m, std::fabs(mid(A[i][j])));
        // Within 2^+-512, so that 1 / s and products of two scales are exact.
        if (m > 0 && std::isfinite(m))
            s[j] = std::ldexp(1.0, -std::clamp(std::ilogb(m), -512, 512));
    }
    return s;
}

// Regularity in the column-scaled norm as well: the same C and E (so
// Krawczyk's operator built from them is unchanged), regular when ||E||_inf
// or ||S^-1 E S||_inf = max_i sum_j |E_ij| s_j / s_i is below 1, the latter
// the infinity norm of the system in the variables y = S^-1 x, with S the
// equilibrating column_scales. Either is sound: rho(|E|) is below both, and
// |I - C A'| <= |E| entrywise for every A' in A. The plain norm lets one
// long column dominate: where two coaxial surfaces of revolution meet
// (wheel2's groove), the hub's angle column is 19 times the thin tube's,
// and E's entry from that column's rotation over the box, in the tube's
// row, is multiplied by 19 too. e is the smaller norm; inv_norm is not set
// (nothing here needs it: use regularity() for the proof's constants).
inline Regularity regularity_scaled(const Mat3& A) {
    Regularity r;
    if (!mid_inverse(A, r.C)) return r;
    r.inverted = true;
    const std::array<double, 3> s = column_scales(A);
    r.E = residual_matrix(r.C, A);
    double e = 0;
    for (int i = 0; i < 3; ++i) {
        double row = 0;
        for (int j = 0; j < 3; ++j) row += mag(r.E[i][j]) * s[j] / s[i];
        if (!(row <= e)) e = row; // NaN propagates as "not bounded"
    }
    const double plain = norm_inf(r.E);
    r.e = std::fmin(e, plain);
    r.regular = r.e < 1.0 && !std::isnan(e) && !std::isnan(plain);
    return r;
}

} // namespace shapes::bake::detail
