// Stages 2 and 3 of the bake for one CSG pair (PairBaker, internal.hpp):
// subdividing the 4D box domain by conditions 5 and 6, and certifying the
// curve's crossings of every accepted box's faces. bake.cpp says why each
// choice is made.
#include "internal.hpp"

namespace shapes::bake::detail {

namespace {

// The least-norm Newton step -J^T (J J^T)^-1 F; false where J J^T is
// singular.
bool least_norm_step(const double (&J)[3][4], const double* F, double* step) {
    double JJ[3][3];
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
            JJ[i][k] = 0;
            for (int j = 0; j < 4; ++j) JJ[i][k] += J[i][j] * J[k][j];
        }
    double y[3];
    curve::cramer3(JJ[0][0], JJ[0][1], JJ[0][2], JJ[1][0], JJ[1][1], JJ[1][2], JJ[2][0], JJ[2][1],
                   JJ[2][2], F[0], F[1], F[2], y[0], y[1], y[2]);
    if (!std::isfinite(y[0] + y[1] + y[2])) return false;
    for (int j = 0; j < 4; ++j) step[j] = J[0][j] * y[0] + J[1][j] * y[1] + J[2][j] * y[2];
    return true;
}

// The null vector of the 3x4 Jacobian, t_k = (-1)^k det D_{-u_k}F.
std::array<double, 4> null_vector(const double (&J)[3][4]) {
    std::array<double, 4> t;
    for (int k = 0; k < 4; ++k) {
        double m[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0, c = 0; j < 4; ++j)
                if (j != k) m[i][c++] = J[i][j];
        const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        t[k] = (k % 2 ? -1.0 : 1.0) * det;
    }
    return t;
}

} // namespace

// The split plane of side d: split_plane's choice, then off_curve's guard.
double PairBaker::split_away(const Box& b, int d, uint64_t salt, const Probe& pr) const {
    return off_curve(b, d, split_plane(b, d, salt, pr), pr);
}

// The last guard on a split plane u_d = s: least-norm Newton from the
// probe's point moved onto the plane finds the curve point nearest it; where
// that point is within 0.05 of the box's width of the plane and the curve
// runs nearly along it there (u_d's share of the tangent, in 3D terms,
// below 0.1), the plane moves 0.2 of the width away from the point, to the
// roomier side, at most three times. split_plane's own test looks at the
// tangent at one point only, and the jittered midpoint it falls back to can
// land next to a curve of constant u_d elsewhere in the box (wheel2's groove:
// a face 1e-5 from a circle of constant tube angle failed every face search
// of the pair's first attempt, 0.13 s of its bake).
double PairBaker::off_curve(const Box& b, int d, double s, const Probe& pr) const {
    const double w = b[d].hi - b[d].lo; // a heuristic: any rounding
    for (int tries = 0; tries < 3; ++tries) {
        double v[4], F[3], J[3][4];
        for (int j = 0; j < 4; ++j) v[j] = pr.u[j];
        v[d] = s;
        if (!onto_curve(b, v, F, J)) return s;
        if (!(std::fabs(v[d] - s) <= 0.05 * w)) return s;
        const std::array<double, 4> t = null_vector(J);
        double most = 0;
        for (int j = 0; j < 4; ++j)
            most = std::fmax(most, std::fabs(t[j]) * (std::fabs(J[0][j]) + std::fabs(J[1][j]) +
                                                      std::fabs(J[2][j])));
        const double share =
            std::fabs(t[d]) * (std::fabs(J[0][d]) + std::fabs(J[1][d]) + std::fabs(J[2][d]));
        if (!(most > 0) || !(share < 0.1 * most)) return s;
        const double moved = v[d] - b[d].lo > b[d].hi - v[d] ? v[d] - 0.2 * w : v[d] + 0.2 * w;
        if (!(moved > b[d].lo + 0.05 * w && moved < b[d].hi - 0.05 * w)) return s;
        if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '8')
            std::fprintf(stderr, "off_curve d %d %.17g -> %.17g (curve at %.17g)\n", d, s, moved,
                         v[d]);
        s = moved;
    }
    return s;
}

// A split across a variable the curve hardly moves in (an arc of constant
// radius on a revolved face: the profile parameter is nearly constant along
// it, and a B-spline arc wiggles about that value) puts a face nearly
// parallel to the curve wherever the plane falls within the curve's range of
// that variable, and the curve then crosses it back and forth at shallow
// angles, where the face search fails. The split then goes outside that
// range: point Newton on the variable the curve moves in most, at five of
// its values across the box, gives the curve's range [a, b] in u_d; the
// plane goes in the middle of the roomier side beyond [a, b] widened by 0.15
// of the box's width. Elsewhere (the curve moves in u_d, Newton finds no
// curve point near the box, or there is no room), split_at.
double PairBaker::split_plane(const Box& b, int d, uint64_t salt, const Probe& pr) const {
    const double fallback = split_at(b, d, salt);
    double u[4];
    for (int i = 0; i < 4; ++i) u[i] = pr.u[i];
    double F[3], J[3][4];
    double g[4];
    for (int j = 0; j < 4; ++j)
        g[j] = std::fabs(pr.J[0][j]) + std::fabs(pr.J[1][j]) + std::fabs(pr.J[2][j]);
    const std::array<double, 4>& t = pr.t;
    double most = 0;
    int p = 0;
    for (int j = 0; j < 4; ++j)
        if (std::fabs(t[j]) * g[j] > most) most = std::fabs(t[j]) * g[j], p = j;
    if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '8')
        std::fprintf(stderr, "split_away d %d [%.17g, %.17g] p %d ratio %g fallback %.17g\n", d,
                     b[d].lo, b[d].hi, p, std::fabs(t[d]) * g[d] / most, fallback);
    if (!(most > 0) || !std::isfinite(most) || p == d) return fallback;
    if (std::fabs(t[d]) * g[d] > 0.1 * most) return fallback;
    int free[3], n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != p) free[n++] = i;
    const double wp = b[p].hi - b[p].lo;
    double a = INFINITY, z = -INFINITY;
    // A curve point near the box will do, inside it or not: the curve's
    // u_d hardly changes along it (that is the case at hand), so Newton
    // only has to converge, to a point within a box width of the box.
    for (double at : {0.5, 0.1, 0.9, 0.3, 0.7}) {
        u[p] = b[p].lo + at * wp;
        bool near = true, converged = false;
        for (int it = 0; it < 10 && near && !converged; ++it) {
            FJ_point(u, F, J);
            NearestScope nearest;
            double h[3];
            curve::cramer3(J[0][free[0]], J[0][free[1]], J[0][free[2]], J[1][free[0]],
                           J[1][free[1]], J[1][free[2]], J[2][free[0]], J[2][free[1]],
                           J[2][free[2]], F[0], F[1], F[2], h[0], h[1], h[2]);
            if (!std::isfinite(h[0] + h[1] + h[2])) return fallback;
            converged = true;
            for (int i = 0; i < 3; ++i) {
                const int v = free[i];
                u[v] -= h[i];
                converged &= std::fabs(h[i]) <= 1e-9 * (b[v].hi - b[v].lo);
                near &=
                    u[v] > b[v].lo - (b[v].hi - b[v].lo) && u[v] < b[v].hi + (b[v].hi - b[v].lo);
            }
        }
        if (!near || !converged) {
            for (int i = 0; i < 4; ++i) u[i] = mid(b[i]);
            continue;
        }
        a = std::fmin(a, u[d]);
        z = std::fmax(z, u[d]);
    }
    if (!(a <= z)) return fallback; // no curve point found near the box
    // The curve points found all lie beside the box in u_d: the box need not
    // hold the curve at all, and cutting it beside a curve it may not hold
    // only slows its exclusion.
    if (z < b[d].lo || a > b[d].hi) return fallback;
    const double w = b[d].hi - b[d].lo;
    const double lo_room = (a - 0.15 * w) - (b[d].lo + 0.1 * w);
    const double hi_room = (b[d].hi - 0.1 * w) - (z + 0.15 * w);
    if (lo_room > 0 && lo_room >= hi_room) return b[d].lo + 0.1 * w + 0.5 * lo_room;
    if (hi_room > 0) return z + 0.15 * w + 0.5 * hi_room;
    return fallback;
}

// Condition 6 for each variable. A box is accepted only with a regular
// variable in each domain, so when neither u0 nor u1 is regular, u2 and u3
// are not tested (the box is split whatever they give).
uint8_t PairBaker::regular_mask(const Interval J[3][4]) const {
    uint8_t mask = 0;
    for (int i = 0; i < 4; ++i) {
        if (i == 2 && !(mask & 3)) break;
        if (regularity_scaled(drop_column(J, i)).regular) mask |= uint8_t(1u << i);
    }
    return mask;
}

// Condition 5 in rotated components. The mean value form bounds each
// Cartesian component of F separately, and a component mixes the directions
// in which F is tight with those in which it is wide: where two coaxial
// surfaces of revolution meet (wheel2's groove), both angles move F along
// the same tangential direction by the hub's radius times the angle boxes,
// and the x and y components inherit that spread, while F's radial part is
// second order in the angles. For any point vector a, a . F(x) lies in
// a . F(m) + sum_j (a . J_j(box)) (x_j - m_j) (mean value theorem on the
// scalar function a . F), so 0 outside it excludes the box. The direction
// minimising sum_j |a . J_j| r_j subject to a . F(m) = 1 (a linear program in
// three unknowns) is at a vertex, where a is orthogonal to two columns of
// the Jacobian: for the midpoint Jacobian these are the six cross products
// J_j x J_k, all tried.
bool PairBaker::excludes_rotated(const Box& b, const Box& m, const Interval Fm[3],
                                 const Interval J[3][4]) const {
    double Jm[3][4];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 4; ++j) Jm[i][j] = mid(J[i][j]);
    Interval d[4];
    for (int j = 0; j < 4; ++j) d[j] = b[j] - m[j];
    for (int j = 0; j < 4; ++j)
        for (int k = j + 1; k < 4; ++k) {
            double a[3];
            for (int i = 0; i < 3; ++i) {
                const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
                a[i] = Jm[i1][j] * Jm[i2][k] - Jm[i2][j] * Jm[i1][k];
            }
            if (!(std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]))) continue;
            if (a[0] == 0 && a[1] == 0 && a[2] == 0) continue;
            Interval s = Interval(a[0]) * Fm[0] + Interval(a[1]) * Fm[1] + Interval(a[2]) * Fm[2];
            for (int l = 0; l < 4; ++l)
                s += (Interval(a[0]) * J[0][l] + Interval(a[1]) * J[1][l] +
                      Interval(a[2]) * J[2][l]) *
                     d[l];
            if (!is_nan(s) && excludes_zero(s)) return true;
        }
    return false;
}

// How much each side's half-width contributes to ||E|| = ||I - C A|| in the
// equilibrated norm (regularity_scaled), to first order: A's entries vary by
// sum_j |dA/du_j| r_j over the box, so side j adds about
// ||S^-1 |C| |H_j| S|| r_j, H_j the second derivatives along u_j. The minor
// tried is the one nearest to regular in the domain that has none yet.
// Halving the side that adds most is what helps condition 6; the 3D extent
// that split_dim weighs is what helps condition 5, and on a box the probe
// puts near the curve condition 6 is what is missing (a thin tube's angle
// over a wide range turns its normal, while the curve runs along the
// revolution angles: split_dim would keep halving those).
int PairBaker::split_for_regularity(const Box& b, const Interval J[3][4], const Interval H[3][4][4],
                                    uint8_t mask) const {
    const bool need_a = !(mask & 3);
    int best_p = -1;
    double best_e = INFINITY;
    Regularity best;
    for (int p = need_a ? 0 : 2; p < (need_a ? 2 : 4); ++p) {
        const Regularity R = regularity_scaled(drop_column(J, p));
        if (!R.inverted) continue;
        if (R.e < best_e) best_e = R.e, best_p = p, best = R;
    }
    if (best_p < 0 || !std::isfinite(best_e)) return -1;
    const std::array<double, 3> s = column_scales(drop_column(J, best_p));
    int cols[3];
    for (int j = 0, n = 0; j < 4; ++j)
        if (j != best_p) cols[n++] = j;
    int d = -1;
    double most = 0;
    for (int j = 0; j < 4; ++j) {
        const double r = 0.5 * (b[j].hi - b[j].lo);
        if (!(r > 0)) continue;
        double norm = 0;
        for (int i = 0; i < 3; ++i) {
            double row = 0;
            for (int n = 0; n < 3; ++n) {
                double ch = 0;
                for (int k = 0; k < 3; ++k) ch += std::fabs(best.C[i][k]) * mag(H[k][cols[n]][j]);
                row += ch * s[n];
            }
            norm = std::fmax(norm, row / s[i]);
        }
        const double c = norm * r;
        if (std::isfinite(c) && c > most) most = c, d = j;
    }
    return d;
}

int PairBaker::split_dim(const Box& b, const Interval J[3][4], const Probe* along_curve) const {
    double g[4], t[4] = {1, 1, 1, 1};
    for (int j = 0; j < 4; ++j) {
        g[j] = 0;
        for (int i = 0; i < 3; ++i) g[j] = std::fmax(g[j], mag(J[i][j]));
    }
    if (along_curve && along_curve->near) {
        // How far the curve (if it is near) moves in each variable, in 3D
        // terms, relative to the most: |t_j| g_j / max_k |t_k| g_k.
        const std::array<double, 4>& tc = along_curve->t;
        double m = 0;
        for (int j = 0; j < 4; ++j) m = std::fmax(m, std::fabs(tc[j]) * g[j]);
        if (m > 0 && std::isfinite(m))
            for (int j = 0; j < 4; ++j) t[j] = std::fabs(tc[j]) * g[j] / m;
    }
    int best = 0, widest = 0;
    double best_s = -1, widest_e = -1;
    double e[4] = {0, 0, 0, 0};
    for (int j = 0; j < 4; ++j) {
        const double w = width(b[j]);
        if (!(w > 0)) continue;
        // An unbounded or NaN derivative: split that side first. A side
        // along which the curve hardly moves is split last: its faces would
        // be nearly parallel to the curve, where crossings are ill-conditioned.
        e[j] = std::isfinite(g[j]) ? w * std::fmax(g[j], 1e-300) : INFINITY;
        const double s = e[j] * (0.05 + t[j]);
        if (s > best_s) best_s = s, best = j;
        if (e[j] > widest_e) widest_e = e[j], widest = j;
    }
    // But not into slabs: a side twice as long (in 3D) as the chosen one
    // dominates F's enclosure and keeps conditions 5 and 6 from holding.
    // Measured (visited boxes, convergence regions), with the point code's
    // own sin and cos: factor 4: wheel2 59 022 and 316, speaker 5 477 and 45;
    // 2: wheel2 47 412 and 316 (its bake 0.557 -> 0.443 s, side by side),
    // speaker 4 715 and 47; 1.5: wheel2 33 559, speaker 48; the other samples
    // keep their regions. (8 before the interval code's centred forms.)
    if (widest_e > 2 * e[best]) return widest;
    return best;
}

// The jittered split point of side d, moved out of the forbidden bands when
// the box leaves room for that.
double PairBaker::split_at(const Box& b, int d, uint64_t salt) const {
    double s = split_point(b[d], jitter(b, salt));
    for (const Band& band : bands_) {
        if (band.var != d || s < band.lo || s > band.hi) continue;
        const double below = band.lo - (band.hi - band.lo) * 0.25;
        const double above = band.hi + (band.hi - band.lo) * 0.25;
        const double lo_room = below - b[d].lo, hi_room = b[d].hi - above;
        // Only where the box leaves a tenth of its width outside the band.
        const double need = 0.1 * (b[d].hi - b[d].lo);
        if (lo_room <= need && hi_room <= need) break;
        s = lo_room > hi_room ? b[d].lo + 0.5 * lo_room : above + 0.5 * hi_room;
    }
    if (!(s > b[d].lo && s < b[d].hi)) s = 0.5 * b[d].lo + 0.5 * b[d].hi;
    return s;
}

// Stage 2: conditions 5 and 6 over a stack of boxes.
bool PairBaker::subdivide(std::vector<std::pair<Box, int>> stack, std::vector<AcceptedBox>& out,
                          std::vector<Box>& unresolved, uint64_t& visited, int& max_depth) {
    RoundingGuard rounding;
    // Unresolved boxes at the depth limit beyond this many mean an area of
    // tangency or coincidence: stop at once rather than exhaust the budget.
    constexpr size_t unresolved_stop = 64;
    while (!stack.empty()) {
        auto [b, depth] = stack.back();
        stack.pop_back();
        ++visited;
        max_depth = std::max(max_depth, depth);

        if (visited > o_.max_boxes || timed_out() || unresolved.size() >= unresolved_stop) {
            unresolved.push_back(b);
            for (auto& s : stack) unresolved.push_back(s.first);
            return false;
        }
        Interval Fv[3], J[3][4];
        FJ(b, Fv, J);
        if (excludes_zero(Fv[0]) || excludes_zero(Fv[1]) || excludes_zero(Fv[2])) continue;
        // Condition 5 again with the mean value form F(m) + J (b - m), which
        // is much tighter than the natural enclosure on small boxes.
        {
            Box m = b;
            for (int j = 0; j < 4; ++j) m[j] = Interval(mid(b[j]));
            Interval Fm[3];
            F(m, Fm);
            bool out = false;
            for (int i = 0; i < 3 && !out; ++i) {
                Interval c = Fm[i];
                for (int j = 0; j < 4; ++j) c += J[i][j] * (b[j] - m[j]);
                out = excludes_zero(intersect(c, Fv[i])) || is_nan(intersect(c, Fv[i]));
                if (is_nan(c)) out = false; // no information
            }
            if (!out) out = excludes_rotated(b, m, Fm, J);
            if (out) continue;
        }
        uint8_t mask = regular_mask(J);
        // Condition 6 again with the Jacobian in mean value form, where the
        // curve is likely near (the probe's Newton step stays in the box):
        // it costs the second derivatives over the box, and a box far from
        // the curve is excluded by condition 5 further down anyway.
        std::optional<Probe> pr_first;
        Interval H[3][4][4];
        bool have_H = false;
        if (!((mask & 3) && (mask & 12))) {
            pr_first = probe(b);
            if (pr_first->near) {
                have_H = true;
                if (tighten_J(b, J, H)) mask = regular_mask(J);
            }
        }
        if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '5' && visited % 5000 == 0) {
            char e[160];
            std::snprintf(e, sizeof e, "mask %d depth %d F [%g,%g] [%g,%g] [%g,%g]", mask, depth,
                          Fv[0].lo, Fv[0].hi, Fv[1].lo, Fv[1].hi, Fv[2].lo, Fv[2].hi);
            trace_box("sample", k_, b, e);
        }
        if ((mask & 3) && (mask & 12)) {
            // A box with no curve point at all is a false box: Krawczyk's
            // operator over the box (u_p over its range) keeps every root,
            // so an empty intersection discards it before any face search.
            const int p = std::countr_zero(unsigned(mask));
            const Regularity R = regularity_scaled(drop_column(J, p));
            Box m = b;
            Vec3 d;
            for (int j = 0, n = 0; j < 4; ++j)
                if (j != p) {
                    m[j] = Interval(mid(b[j]));
                    d[n++] = b[j] - m[j];
                }
            Interval Fm[3];
            F(m, Fm);
            const Vec3 CF = mul(R.C, Vec3{Fm[0], Fm[1], Fm[2]});
            const Vec3 Ed = mul(R.E, d);
            bool empty = false;
            for (int j = 0, n = 0; j < 4; ++j)
                if (j != p) {
                    const Interval K = m[j] - CF[n] + Ed[n];
                    if (K.hi < b[j].lo || K.lo > b[j].hi) empty = true;
                    ++n;
                }
            if (empty) {
                ++st_.false_boxes;
                continue;
            }
            if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '7') {
                char e[64];
                std::snprintf(e, sizeof e, "mask %d depth %d", mask, depth);
                trace_box("accepted", k_, b, e);
            }
            AcceptedBox a;
            a.box = b;
            a.mask = mask;
            a.depth = depth;
            out.push_back(std::move(a));
            continue;
        }
        // The resolution floor: a box whose 3D extent (sum of width times
        // the largest derivative, relative to the model's size) is below
        // 1e-10 and still not parameterizable is at a tangency, a coincident
        // area or a singular point; smaller boxes would not change that.
        // Without the floor a coincident area is split towards the depth
        // limit everywhere, and that takes exponentially long.
        double extent = 0;
        for (int j = 0; j < 4; ++j) {
            double g = 0;
            for (int i = 0; i < 3; ++i) g = std::fmax(g, mag(J[i][j]));
            extent += width(b[j]) * g;
        }
        // Surfaces that touch or coincide over an area: the normals at the
        // box's centre are parallel. Many such boxes end the pair at once.
        const Probe pr = pr_first ? *pr_first : probe(b);
        {
            const auto& Jp = pr.J;
            double na[3], nb[3];
            for (int i = 0; i < 3; ++i) {
                const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
                na[i] = Jp[i1][0] * Jp[i2][1] - Jp[i2][0] * Jp[i1][1];
                nb[i] = Jp[i1][2] * Jp[i2][3] - Jp[i2][2] * Jp[i1][3];
            }
            double c[3];
            for (int i = 0; i < 3; ++i) {
                const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
                c[i] = na[i1] * nb[i2] - na[i2] * nb[i1];
            }
            const double la = std::sqrt(na[0] * na[0] + na[1] * na[1] + na[2] * na[2]);
            const double lb = std::sqrt(nb[0] * nb[0] + nb[1] * nb[1] + nb[2] * nb[2]);
            const double lc = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
            if (la > 0 && lb > 0 && lc <= 1e-6 * la * lb && ++parallel_ > 256) {
                unresolved.push_back(b);
                for (auto& st : stack) unresolved.push_back(st.first);
                return false;
            }
        }
        if (depth >= o_.max_depth || extent < 1e-10) {
            if (debugging()) trace_box("depth limit", k_, b);
            unresolved.push_back(b);
            continue;
        }
        int d = -1;
        if (have_H) d = split_for_regularity(b, J, H, mask);
        if (d < 0) d = split_dim(b, J, &pr);
        const double s = split_away(b, d, salt_ * 7919 + uint64_t(depth), pr);
        if (debugging() && depth > 90 && std::getenv("SHAPES_BAKE_DEBUG")[0] == '4') {
            char e[64];
            std::snprintf(e, sizeof e, "split %d at %.17g depth %d", d, s, depth);
            trace_box("deep", k_, b, e);
        }
        Box lo = b, hi = b;
        lo[d].hi = s;
        hi[d].lo = s;
        stack.push_back({hi, depth + 1});
        stack.push_back({lo, depth + 1});
    }
    return unresolved.empty();
}

// Krawczyk's operator on box bx over the variables other than u_p (u_p over
// Ib), iterated while it contracts: every root of F in bx with u_p in Ib
// stays in X; empty when there is none.
PairBaker::Contracted PairBaker::contract(int p, Interval Ib, const Box& bx, int max_steps) const {
    Contracted out;
    out.done = true;
    Vec3& X = out.X;
    for (int j = 0, n = 0; j < 4; ++j)
        if (j != p) X[n++] = bx[j];
    bool& empty = out.empty;
    for (int it = 0; it < max_steps && !empty; ++it) {
        Interval Fv[3], J[3][4];
        FJ(with_dependent(p, Ib, X), Fv, J);
        if (excludes_zero(Fv[0]) || excludes_zero(Fv[1]) || excludes_zero(Fv[2])) {
            empty = true;
            break;
        }
        Regularity R = regularity_scaled(drop_column(J, p));
        if (!R.regular && tighten_J(with_dependent(p, Ib, X), J))
            R = regularity_scaled(drop_column(J, p));
        if (!R.regular) break; // cannot be in an accepted box; keep X as is
        Vec3 m, d;
        for (int j = 0; j < 3; ++j) {
            m[j] = Interval(mid(X[j]));
            d[j] = X[j] - m[j];
        }
        Interval Fm[3];
        F(with_dependent(p, Ib, m), Fm);
        const Vec3 CF = mul(R.C, Vec3{Fm[0], Fm[1], Fm[2]});
        const Vec3 Ed = mul(R.E, d);
        double before = 0, after = 0;
        for (int j = 0; j < 3; ++j) {
            const Interval n = intersect(m[j] - CF[j] + Ed[j], X[j]);
            if (is_nan(n)) {
                empty = true;
                break;
            }
            before = std::fmax(before, width(X[j]));
            after = std::fmax(after, width(n));
            X[j] = n;
        }
        if (!(after < 0.98 * before)) break;
    }
    return out;
}

// One Krawczyk step on face box x (variable j fixed): K over the three free
// variables. inside: K lies in the interior of x (a unique root in x);
// empty: K misses x (no root).
bool PairBaker::krawczyk_face(const Box& x, int j, Vec3& K, bool& inside, bool& empty,
                              Interval (*Jx)[4]) const {
    Interval Fv[3], J[3][4];
    FJ(x, Fv, J);
    // J as it is when the function returns (tightened or not), into Jx.
    struct Out {
        const Interval (&J)[3][4];
        Interval (*to)[4];
        ~Out() {
            if (to)
                for (int r = 0; r < 3; ++r)
                    for (int i = 0; i < 4; ++i) to[r][i] = J[r][i];
        }
    } out{J, Jx};
    inside = empty = false;
    if (excludes_zero(Fv[0]) || excludes_zero(Fv[1]) || excludes_zero(Fv[2])) {
        empty = true;
        return true;
    }
    Regularity R = regularity_scaled(drop_column(J, j));
    if (!R.regular && tighten_J(x, J)) R = regularity_scaled(drop_column(J, j));
    if (!R.regular) {
        // Condition 5 in the mean value form F(m) + J (x - m), much tighter
        // than the natural enclosure on small boxes.
        Box xm = x;
        for (int i = 0; i < 4; ++i)
            if (i != j) xm[i] = Interval(mid(x[i]));
        Interval Fm[3];
        F(xm, Fm);
        for (int r = 0; r < 3; ++r) {
            Interval c = Fm[r];
            for (int i = 0; i < 4; ++i)
                if (i != j) c += J[r][i] * (x[i] - xm[i]);
            if (!is_nan(c) && excludes_zero(c)) {
                empty = true;
                return true;
            }
        }
        return false;
    }
    Box xm = x;
    int free[3], n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != j) free[n++] = i;
    Vec3 d;
    for (int i = 0; i < 3; ++i) {
        const double mi = mid(x[free[i]]);
        xm[free[i]] = Interval(mi);
        d[i] = x[free[i]] - Interval(mi);
    }
    Interval Fm[3];
    F(xm, Fm);
    const Vec3 CF = mul(R.C, Vec3{Fm[0], Fm[1], Fm[2]});
    const Vec3 Ed = mul(R.E, d);
    inside = true;
    for (int i = 0; i < 3; ++i) {
        K[i] = xm[free[i]] - CF[i] + Ed[i];
        if (is_nan(K[i])) return false;
        const Interval X = x[free[i]];
        if (K[i].hi < X.lo || K[i].lo > X.hi) empty = true;
        if (!(K[i].lo > X.lo && K[i].hi < X.hi)) inside = false;
    }
    if (empty) inside = false;
    return true;
}

// Stage 3, one face: every crossing of the curve with {u_j = c} on the face
// of box b, each certified unique in its own small box. The search runs over
// the face inflated by a hair (and each sub-box inflated by a little), so a
// crossing on an edge or corner of the face, or on a split line of the
// search, is still certified; crossings entirely outside the face are
// dropped, and those that straddle its border are marked as lying on the
// neighbouring faces too (`faces`). False when the face could not be
// resolved within the budget.
bool PairBaker::face_search(const Box& b, const Box& region, int j, int side,
                            std::vector<Crossing>& out) {
    int free[3], n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != j) free[n++] = i;
    const double c = side ? b[j].hi : b[j].lo;
    Box face = region;
    face[j] = Interval(c);
    for (int i = 0; i < 3; ++i) {
        const double d = 1e-9 * width(domain_[free[i]]);
        face[free[i]] = Interval(-(d - face[free[i]].lo), face[free[i]].hi + d);
    }
    std::vector<std::pair<Box, int>> stack{{face, 0}};
    int steps = 0;
    while (!stack.empty()) {
        auto [x0, depth] = stack.back();
        stack.pop_back();
        if (++steps > 65536 || timed_out()) {
            if (debugging())
                trace_box("face: steps", k_, x0,
                          j == 0   ? "j0"
                          : j == 1 ? "j1"
                          : j == 2 ? "j2"
                                   : "j3");
            return false;
        }
        Box x = x0;
        for (int i = 0; i < 3; ++i) {
            // A few ulps at least: a variable that enters F linearly has a
            // Krawczyk image about one ulp wide at its root, which a box
            // contracted to that width would never hold strictly inside.
            const double e = 0.02 * width(x[free[i]]) + 4 * mag(x[free[i]]) * 0x1p-52 + 1e-300;
            x[free[i]] = Interval(-(e - x[free[i]].lo), x[free[i]].hi + e);
        }
        Vec3 K;
        bool inside = false, empty = false;
        Interval Jx[3][4];
        const bool ok = krawczyk_face(x, j, K, inside, empty, Jx);
        if (ok && empty) continue;
        if (ok && inside) {
            // Unique root in x, and it lies in K. The crossing's box is a
            // tight one about the root polished by point Newton, proven by
            // Krawczyk: K(t) inside x puts t's unique root in x, where the
            // root is unique too, so it is the same root (t need not lie in
            // x). Polished from K's midpoint first: that mostly proves at
            // once. Where it does not, K is refined first by epsilon
            // inflation (Y inflated, K(Y) strictly inside Y proves the root,
            // the same one, lies in K(Y)), and the root polished from the
            // refined box; where the tight box still fails, the crossing
            // keeps the refined box. (The refinement alone was a third of
            // the face searches' Krawczyk steps, 5352 of 17 472 on wheel2.)
            Box y = x;
            for (int i = 0; i < 3; ++i) y[free[i]] = K[i];
            Crossing cr;
            cr.var = j;
            cr.value = c;
            auto tight = [&](const Box& from) {
                cr.point = polish(from, j);
                Box t = from;
                for (int i = 0; i < 3; ++i) {
                    const double v = cr.point[free[i]];
                    const double e = 1e-13 * std::fmax(1.0, width(domain_[free[i]])) +
                                     8 * std::fabs(v) * 0x1p-52;
                    t[free[i]] = Interval(-(e - v), v + e);
                }
                Vec3 Kt;
                bool in_t = false, em_t = false;
                bool valid = true;
                for (int i = 0; i < 3; ++i) valid &= !is_nan(t[free[i]]);
                bool kok = valid && krawczyk_face(t, j, Kt, in_t, em_t);
                for (int i = 0; kok && i < 3; ++i)
                    kok = Kt[i].lo >= x[free[i]].lo && Kt[i].hi <= x[free[i]].hi;
                if (!(kok && in_t)) {
                    if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '3')
                        std::fprintf(stderr, "bake: tight box failed valid %d kok %d empty %d\n",
                                     int(valid), int(kok), int(em_t));
                    return false;
                }
                cr.box = t;
                for (int i = 0; i < 3; ++i) cr.box[free[i]] = Kt[i];
                return true;
            };
            if (tight(y)) {
                y = cr.box;
            } else {
                for (int it = 0; it < 40; ++it) {
                    double w = 0;
                    for (int i = 0; i < 3; ++i)
                        w = std::fmax(w,
                                      width(y[free[i]]) / std::fmax(1.0, width(domain_[free[i]])));
                    if (w <= 1e-13) break;
                    Box yi = y;
                    for (int i = 0; i < 3; ++i) {
                        Interval& v = yi[free[i]];
                        const double e = 0.1 * width(v) + 4 * std::fabs(mid(v)) * 0x1p-52 + 1e-300;
                        v = intersect(Interval(-(e - v.lo), v.hi + e), x[free[i]]);
                    }
                    Vec3 K2;
                    bool in2 = false, em2 = false;
                    if (!krawczyk_face(yi, j, K2, in2, em2) || !in2) break;
                    double before = 0, after = 0;
                    for (int i = 0; i < 3; ++i) {
                        before = std::fmax(before, width(y[free[i]]));
                        after = std::fmax(after, width(K2[i]));
                    }
                    for (int i = 0; i < 3; ++i) y[free[i]] = K2[i];
                    if (!(after < 0.7 * before)) break;
                }
                if (tight(y))
                    y = cr.box;
                else
                    cr.box = y;
            }
            cr.faces = uint8_t(1u << (2 * j + side));
            if (debugging()) {
                double w = 0;
                for (int i = 0; i < 3; ++i) w = std::fmax(w, width(cr.box[free[i]]));
                if (w > 1e-9) trace_box("wide crossing", k_, cr.box);
            }
            bool outside = false;
            for (int i = 0; i < 3; ++i) {
                const int v = free[i];
                const Interval yv = y[v], bv = b[v];
                if (yv.hi < bv.lo || yv.lo > bv.hi) outside = true;
                if (yv.lo <= bv.lo) cr.faces |= uint8_t(1u << (2 * v));
                if (yv.hi >= bv.hi) cr.faces |= uint8_t(1u << (2 * v + 1));
            }
            if (!outside) out.push_back(cr);
            continue;
        }
        // Contract if that helps, else split.
        if (ok) {
            bool contracted = false;
            Box y = x0;
            for (int i = 0; i < 3; ++i) {
                const Interval v = intersect(K[i], x0[free[i]]);
                if (is_nan(v)) {
                    contracted = false;
                    break;
                }
                if (width(v) < 0.5 * width(x0[free[i]])) contracted = true;
                y[free[i]] = v;
            }
            bool degenerate = false;
            for (int i = 0; i < 3; ++i) degenerate |= !(width(y[free[i]]) > 0);
            if (contracted && !degenerate) {
                if (depth + 1 > o_.max_face_depth * 2) return false;
                stack.push_back({y, depth + 1});
                continue;
            }
        }
        if (depth >= o_.max_face_depth) {
            if (debugging()) {
                char e[64];
                std::snprintf(e, sizeof e, "j%d ok=%d", j, int(ok));
                trace_box("face: depth", k_, x0, e);
            }
            return false;
        }
        // The split side by width times the largest derivative, from the
        // Jacobian krawczyk_face just had over x (x0 inflated by 2%).
        int d = free[0];
        double best = -1;
        for (int i = 0; i < 3; ++i) {
            double g = 0;
            for (int r = 0; r < 3; ++r) g = std::fmax(g, mag(Jx[r][free[i]]));
            const double s = width(x0[free[i]]) * (std::isfinite(g) ? std::fmax(g, 1e-300) : 1e300);
            if (s > best) best = s, d = free[i];
        }
        const double s = split_point(x0[d], jitter(x0, salt_ * 7919 + 77 + uint64_t(depth)));
        Box lo = x0, hi = x0;
        lo[d].hi = s;
        hi[d].lo = s;
        stack.push_back({hi, depth + 1});
        stack.push_back({lo, depth + 1});
    }
    return true;
}

// The root certified in y (u_j fixed), to full precision: point Newton from
// the box's midpoint, kept only while it stays inside the box (the root is
// unique there, so a convergent iterate inside it is that root).
std::array<double, 4> PairBaker::polish(const Box& y, int j) const {
    std::array<double, 4> u, best;
    for (int i = 0; i < 4; ++i) u[i] = mid(y[i]);
    best = u;
    int free[3], n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != j) free[n++] = i;
    for (int it = 0; it < 8; ++it) {
        double F[3], J[3][4];
        FJ_point(u.data(), F, J);
        NearestScope nearest;
        double h[3];
        curve::cramer3(J[0][free[0]], J[0][free[1]], J[0][free[2]], J[1][free[0]], J[1][free[1]],
                       J[1][free[2]], J[2][free[0]], J[2][free[1]], J[2][free[2]], F[0], F[1], F[2],
                       h[0], h[1], h[2]);
        bool inside = true;
        for (int i = 0; i < 3; ++i) {
            u[free[i]] -= h[i];
            inside &= contains(y[free[i]], u[free[i]]);
        }
        if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '3')
            std::fprintf(stderr, "bake: polish it %d |F| %g h %g %g %g inside %d\n", it,
                         std::fabs(F[0]) + std::fabs(F[1]) + std::fabs(F[2]), h[0], h[1], h[2],
                         int(inside));
        if (!inside || !std::isfinite(h[0] + h[1] + h[2])) break;
        best = u;
    }
    return best;
}

// The curve's tangent at u: the null vector of the 3x4 Jacobian, t_k =
// (-1)^k det D_{-u_k}F (point arithmetic; only its signs are used, and only
// where they are clear).
std::array<double, 4> PairBaker::tangent(const Box& x) const {
    return probe(x).t;
}

// Least-norm Newton from v onto the curve: true when the steps converge
// (below 1e-9 of the box's sides) without leaving the box widened by its
// width on every side; F and J are then those at the point reached.
bool PairBaker::onto_curve(const Box& x, double* v, double* F, double (&J)[3][4]) const {
    NearestScope nearest;
    for (int it = 0; it < 8; ++it) {
        FJ_point(v, F, J);
        double step[4];
        if (!least_norm_step(J, F, step)) return false;
        bool converged = true;
        for (int j = 0; j < 4; ++j) {
            v[j] -= step[j];
            converged &= std::fabs(step[j]) <= 1e-9 * (x[j].hi - x[j].lo);
            if (!(v[j] >= x[j].lo - (x[j].hi - x[j].lo) && v[j] <= x[j].hi + (x[j].hi - x[j].lo)))
                return false;
        }
        if (converged) {
            FJ_point(v, F, J);
            return std::isfinite(F[0] + F[1] + F[2]);
        }
    }
    return false;
}

PairBaker::Probe PairBaker::probe(const Box& x) const {
    Probe pr;
    double* u = pr.u;
    for (int i = 0; i < 4; ++i) u[i] = mid(x[i]);
    FJ_point(u, pr.F, pr.J);
    double step[4];
    {
        NearestScope nearest;
        pr.near = least_norm_step(pr.J, pr.F, step);
    }
    for (int j = 0; j < 4 && pr.near; ++j)
        pr.near = std::fabs(step[j]) <= 0.5 * (x[j].hi - x[j].lo);
    // Near the curve, the tangent (and the Jacobian the callers weigh sides
    // by) is taken on the curve, where the least-norm steps converge to.
    // Off the curve the null vector of J tilts by about |F| over the
    // smallest singular value: on a thin surface of revolution coaxial with
    // the other one (a groove's torus on a hub), a curve of constant tube
    // angle then looked as if it moved in that angle.
    if (pr.near) {
        double v[4], F[3], J[3][4];
        for (int j = 0; j < 4; ++j) v[j] = u[j] - step[j];
        if (onto_curve(x, v, F, J)) {
            for (int j = 0; j < 4; ++j) u[j] = v[j];
            for (int i = 0; i < 3; ++i) {
                pr.F[i] = F[i];
                for (int j = 0; j < 4; ++j) pr.J[i][j] = J[i][j];
            }
        }
    }
    NearestScope nearest;
    pr.t = null_vector(pr.J);
    return pr;
}

// A crossing on more than one face of a box (an edge or a corner) is an end
// of an arc in the box only if the curve enters the box there: one of +-t
// points inwards through every face it lies on. 1: enters, 0: only touches,
// -1: cannot tell (the tangent runs along a face).
int PairBaker::enters(const Crossing& c) const {
    const std::array<double, 4> t = tangent(c.box);
    const double tn = std::fabs(t[0]) + std::fabs(t[1]) + std::fabs(t[2]) + std::fabs(t[3]);
    bool plus = true, minus = true;
    for (int v = 0; v < 4; ++v)
        for (int side = 0; side < 2; ++side) {
            if (!(c.faces & (1u << (2 * v + side)))) continue;
            const double inward = side == 0 ? t[v] : -t[v];
            if (!(std::fabs(inward) > 1e-7 * tn)) return -1;
            plus &= inward > 0;
            minus &= inward < 0;
        }
    return (plus || minus) ? 1 : 0;
}

void PairBaker::diagnose_unresolved(const Box& hull, const std::vector<Box>& boxes,
                                    const char* budget) {
    diagnose_unresolved(hull, boxes, budget,
                        "the curve could not be isolated within the bake's limits (ill-conditioned "
                        "surfaces near each other); raise the limits (shapesc bake --max-depth, "
                        "--max-boxes, --time-limit) or separate the surfaces",
                        0.0);
}

void PairBaker::diagnose_unresolved(const Box& hull, const std::vector<Box>& boxes,
                                    const std::string& condition, const std::string& advice,
                                    double near_singular) {
    auto cross = [](const double* a, const double* b, double* r) {
        r[0] = a[1] * b[2] - a[2] * b[1];
        r[1] = a[2] * b[0] - a[0] * b[2];
        r[2] = a[0] * b[1] - a[1] * b[0];
    };
    auto norm = [](const double* a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); };
    // The geometry at the centre and the corners of the first unresolved
    // boxes: the smallest |f_u x f_v| / (|f_u| |f_v|) of each patch (a pole
    // or collapsed edge where it is near 0), and the smallest angle between
    // the normals (a tangency).
    double sa = INFINITY, sb = INFINITY, angle = INFINITY;
    for (size_t q = 0; q < boxes.size() && q < 16; ++q)
        for (int corner = 0; corner <= 16; ++corner) {
            double u[4];
            for (int i = 0; i < 4; ++i)
                u[i] = corner == 16 ? mid(boxes[q][i])
                                    : ((corner >> i) & 1 ? boxes[q][i].hi : boxes[q][i].lo);
            double Fv[3], J[3][4];
            FJ_point(u, Fv, J);
            double ca[4][3];
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 3; ++i) ca[j][i] = J[i][j];
            double na[3], nb[3], nn[3];
            cross(ca[0], ca[1], na);
            cross(ca[2], ca[3], nb);
            cross(na, nb, nn);
            // |f_u x f_v| / max(|f_u|, |f_v|)^2: near 0 where the two
            // tangents are parallel or one of them vanishes (a pole).
            const double la = std::fmax(norm(ca[0]), norm(ca[1]));
            const double lb = std::fmax(norm(ca[2]), norm(ca[3]));
            const double xa = norm(na) / std::fmax(la * la, 1e-300);
            const double xb = norm(nb) / std::fmax(lb * lb, 1e-300);
            if (std::isfinite(xa)) sa = std::fmin(sa, xa);
            if (std::isfinite(xb)) sb = std::fmin(sb, xb);
            if (corner == 16) {
                const double an = norm(nn) / std::fmax(norm(na) * norm(nb), 1e-300);
                if (std::isfinite(an)) angle = std::fmin(angle, an);
            }
        }
    const PairDesc& p = m_.pairs[k_];
    const std::string A = m_.patches[p.a].name, B = m_.patches[p.b].name;
    if (sa < 1e-4 || sb < 1e-4) {
        const std::string which = sa < sb ? A : B;
        diagnose(hull, "singular parameterization",
                 "the intersection curve runs through a singular point of patch " + which +
                     " (a pole, or an edge collapsed to a point, such as a sphere's pole or a "
                     "revolved profile touching the axis); move or rotate the operand so the "
                     "curve misses that point, or build the surface without one (cubesphere, "
                     "the five-patch cylinder caps)");
    } else if (angle < 1e-3) {
        diagnose(hull, "tangency",
                 "the surfaces of " + A + " and " + B +
                     " touch tangentially or coincide here, so the curve is not isolated; move "
                     "or resize one operand so that they cross at an angle (or not at all)");
    } else if (near_singular > 0 && (sa < near_singular || sb < near_singular)) {
        // Not singular, but badly conditioned there: the Jacobian's
        // smallest singular value is that fraction of its largest, so proofs
        // need correspondingly small pieces and can run out of a budget.
        const std::string which = sa < sb ? A : B;
        char ratio[32];
        std::snprintf(ratio, sizeof ratio, "%.2g", std::fmin(sa, sb));
        diagnose(hull, condition + " near a singular point",
                 "the curve runs within a small distance of a singular point of patch " + which +
                     " (|f_u x f_v| / |f|^2 = " + ratio +
                     " here: a pole or an edge collapsed to a point), where its parameterization "
                     "is ill-conditioned; move the operand so the curve passes farther from that "
                     "point, build the surface without one, or raise the limits (" +
                     advice + ")");
    } else {
        diagnose(hull, condition, advice);
    }
}

bool PairBaker::curves(const std::vector<Box>& seeds, PairWork& work) {
    std::vector<std::pair<Box, int>> stack;
    for (const Box& s : seeds) stack.push_back({s, 0});
    std::vector<Box> unresolved;
    uint64_t visited = 0;
    int max_depth = 0;
    auto unresolved_diag = [&](const char* what) {
        Box all = unresolved[0];
        for (const Box& u : unresolved)
            for (int i = 0; i < 4; ++i) all[i] = hull(all[i], u[i]);
        diagnose_unresolved(all, unresolved, what);
    };
    std::vector<AcceptedBox>& boxes = work.boxes;
    bool ok = subdivide(std::move(stack), boxes, unresolved, visited, max_depth);
    st_.boxes_visited += visited;
    st_.max_depth_reached = std::max(st_.max_depth_reached, max_depth);
    if (!ok) {
        unresolved_diag(visited > o_.max_boxes ? "box budget exhausted"
                        : timed_out()          ? "time limit"
                                               : "depth limit");
        return false;
    }
    // Stage 3: crossings of every face; failed boxes are split and retried.
    RoundingGuard rounding;
    std::vector<AcceptedBox> done;
    for (int round = 0; !boxes.empty(); ++round) {
        std::vector<std::pair<Box, int>> retry;
        for (AcceptedBox& a : boxes) {
            // The faces the curve can cross at all. Krawczyk's operator over
            // the box for a regular u_p keeps every curve point of the box
            // in b[p] x X; when X lies strictly inside the box's other sides,
            // only the two u_p faces can hold crossings, and the six others
            // are not searched. Those are where searches are slow or fail:
            // faces nearly parallel to the curve (a variable the curve
            // hardly moves in, such as the profile parameter along an arc of
            // constant radius), which the curve need not cross at all.
            //
            // Each further regular variable is contracted from the region
            // the ones before left, which holds every curve point of the box.
            //
            // The same X bounds every curve point of the box, so the faces
            // searched are searched only over X (region), and a face of a
            // variable j != p whose value lies outside X_j holds none. Face
            // searches over the whole face spend most of their boxes far
            // from the curve, where the natural enclosure of F is loose.
            uint8_t search = 0xff; // bit 2 j + side
            Box region = a.box;
            for (int p = 0; p < 4; ++p) {
                if (!((a.mask >> p) & 1)) continue;
                const Contracted X = contract(p, region[p], region);
                if (X.empty) {
                    search = 0;
                    break;
                }
                for (int j = 0, n = 0; j < 4; ++j)
                    if (j != p) {
                        const Interval x = intersect(X.X[n++], region[j]);
                        if (is_nan(x)) {
                            search = 0;
                            break;
                        }
                        region[j] = x;
                    }
                if (!search) break;
                for (int j = 0; j < 4; ++j) {
                    if (!(region[j].lo > a.box[j].lo)) continue;
                    search &= uint8_t(~(1u << (2 * j)));
                }
                for (int j = 0; j < 4; ++j) {
                    if (!(region[j].hi < a.box[j].hi)) continue;
                    search &= uint8_t(~(1u << (2 * j + 1)));
                }
            }
            bool good = true;
            for (int j = 0; j < 4 && good; ++j)
                for (int side = 0; side < 2 && good; ++side) {
                    if (!((search >> (2 * j + side)) & 1)) continue;
                    good = face_search(a.box, region, j, side, a.crossings);
                    if (!good) {
                        const double c = side ? a.box[j].hi : a.box[j].lo;
                        // A narrow band: the plane moves off the value it
                        // had, not out of the whole region.
                        const double w = std::clamp(width(a.box[j]), 1e-9 * width(domain_[j]),
                                                    2e-3 * width(domain_[j]));
                        forbid(j, c - 2 * w, c + 2 * w);
                    }
                }
            const bool faces_ok = good;
            // A crossing on an edge is found on each face of it: merge them,
            // then keep edge and corner crossings only where the curve enters.
            if (good) {
                std::vector<Crossing> merged;
                for (const Crossing& c : a.crossings) {
                    bool dup = false;
                    for (Crossing& m : merged) {
                        bool overlap = true;
                        for (int i = 0; i < 4; ++i)
                            overlap &= !(c.box[i].hi < m.box[i].lo || c.box[i].lo > m.box[i].hi);
                        if (overlap) {
                            m.faces |= c.faces;
                            dup = true;
                            break;
                        }
                    }
                    if (!dup) merged.push_back(c);
                }
                a.crossings.clear();
                for (const Crossing& c : merged) {
                    if (std::popcount(unsigned(c.faces)) == 1) {
                        a.crossings.push_back(c);
                        continue;
                    }
                    const int e = enters(c);
                    if (e < 0) good = false;
                    if (e == 1) a.crossings.push_back(c);
                }
                good = good && a.crossings.size() % 2 == 0;
            }
            if (good) {
                if (a.crossings.empty())
                    ++st_.false_boxes;
                else
                    done.push_back(std::move(a));
                continue;
            }
            if (debugging()) {
                char extra[128];
                std::snprintf(extra, sizeof extra, "faces_ok=%d crossings=%zu round=%d",
                              int(faces_ok), a.crossings.size(), round);
                trace_box("box retry", k_, a.box, extra);
            }
            if (round >= 6 || timed_out()) {
                unresolved.push_back(a.box);
                continue;
            }
            // Split across the box's widest scaled side, off-centre.
            Interval Fv[3], J[3][4];
            FJ(a.box, Fv, J);
            const Probe pr = probe(a.box);
            const int d = split_dim(a.box, J, &pr);
            const double s = split_away(a.box, d, salt_ * 7919 + 1000 + uint64_t(round), pr);
            Box lo = a.box, hi = a.box;
            lo[d].hi = s;
            hi[d].lo = s;
            retry.push_back({lo, a.depth + 1});
            retry.push_back({hi, a.depth + 1});
        }
        boxes.clear();
        if (!unresolved.empty()) {
            unresolved_diag("face crossings unresolved");
            mark_retryable();
            return false;
        }
        if (retry.empty()) break;
        uint64_t v2 = 0;
        int d2 = 0;
        if (!subdivide(std::move(retry), boxes, unresolved, v2, d2)) {
            st_.boxes_visited += v2;
            unresolved_diag("face crossings unresolved");
            mark_retryable();
            return false;
        }
        st_.boxes_visited += v2;
    }
    boxes = std::move(done);
    st_.boxes_accepted += boxes.size();
    return true;
}

} // namespace shapes::bake::detail
