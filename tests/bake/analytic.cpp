#include "analytic.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace shapes::test {

namespace {

constexpr long double kPi = 3.141592653589793238462643383279502884L;

long double wrap2pi(long double t) {
    t = std::fmod(t, 2 * kPi);
    return t < 0 ? t + 2 * kPi : t;
}
long double hypot2(long double a, long double b) {
    return std::sqrt(a * a + b * b);
}
long double norm(const P3& p) {
    return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
}
P3 sub(const P3& a, const P3& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
long double dot(const P3& a, const P3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
P3 cross(const P3& a, const P3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
P3 unit(const P3& a) {
    const long double n = norm(a);
    return {a[0] / n, a[1] / n, a[2] / n};
}

// |p - c1| = r1 and |p - c2| = r2: a circle about the axis c1 -> c2; t is the
// angle about that axis.
Analytic two_spheres(const std::string& name, P3 c1, long double r1, P3 c2, long double r2) {
    Analytic a;
    a.name = name;
    a.off = [=](const P3& p) {
        return std::max(std::fabs(norm(sub(p, c1)) - r1), std::fabs(norm(sub(p, c2)) - r2));
    };
    a.component = [](const P3&) { return 0; };
    const P3 n = unit(sub(c2, c1));
    // Any direction not along n, made orthogonal to it.
    const P3 helper = std::fabs(n[0]) < 0.9L ? P3{1, 0, 0} : P3{0, 1, 0};
    const P3 e1 = unit(cross(n, helper));
    const P3 e2 = cross(n, e1);
    a.param = [=](const P3& p) {
        const P3 q = sub(p, c1);
        return wrap2pi(std::atan2(dot(q, e2), dot(q, e1)));
    };
    return a;
}

Analytic make(const std::string& name) {
    // sphere(1) against sphere(0.8) at (0, 0.9, 0): the circle y = 0.65.
    if (name.rfind("spheres", 0) == 0 && name.rfind("spheres_seam", 0) != 0) {
        Analytic a = two_spheres(name, {0, 0, 0}, 1, {0, 0.9, 0}, 0.8);
        a.samples = 13000;
        if (name == "spheres_small") a.k = 1e-6L, a.samples = 2000;
        if (name == "spheres_large") a.k = 1e6L, a.samples = 2000;
        return a;
    }
    // sphere(1) against sphere(0.7) at (0.5, 0, 0): the circle x = 0.76.
    if (name == "spheres_seam") {
        Analytic a = two_spheres(name, {0, 0, 0}, 1, {0.5, 0, 0}, 0.7);
        a.samples = 13000;
        return a;
    }
    // A circle 1e-3 (sphere_pole) or 1e-6 (sphere_pole_near) from the first
    // sphere's north pole.
    if (name == "sphere_pole" || name == "sphere_pole_near") {
        const double rb = name == "sphere_pole" ? 0.49383894427671804 : 0.49480694959656235;
        Analytic a =
            two_spheres(name, {0, 0, 0}, 1, {0.479425538604203, 0, 0.8775825618903728}, rb);
        a.expect = Expect::Pole;
        a.exceptional = {{0, 0, 1}};
        a.diagnostic_patches = {{0, 1}};
        a.patches_at = [](int, long double) { return std::pair<int, int>{0, 1}; };
        a.condition_words = {"singular", "pole"};
        a.samples = 4000;
        return a;
    }
    // Steinmetz, radii 1 and 0.5: x^2 + y^2 = 1, y^2 + z^2 = 0.25; the
    // component by the sign of x, t the angle of the second cylinder's
    // parameterization, (y, z) = 0.5 (sin t, -cos t).
    if (name.rfind("cylinders", 0) == 0 && name != "cylinders_tangent") {
        Analytic a;
        a.name = name;
        a.components = 2;
        a.off = [](const P3& p) {
            return std::max(std::fabs(hypot2(p[0], p[1]) - 1),
                            std::fabs(hypot2(p[1], p[2]) - 0.5L));
        };
        a.component = [](const P3& p) { return p[0] > 0 ? 0 : 1; };
        a.param = [](const P3& p) { return wrap2pi(std::atan2(p[1], -p[2])); };
        a.samples = 13000;
        if (name == "cylinders_small") a.k = 1e-6L, a.samples = 2000;
        if (name == "cylinders_large") a.k = 1e6L, a.samples = 2000;
        return a;
    }
    // Steinmetz, equal radii: the ellipses z = x (component 0) and z = -x
    // (component 1), both (cos t, sin t, +-cos t), crossing at t = pi/2 and
    // 3 pi/2, where the two cylinders are tangent. Side quarter k of the
    // first cylinder is patch k, of the second patch 14 + k.
    if (name == "cylinders_tangent") {
        Analytic a;
        a.name = name;
        a.expect = Expect::Tangent;
        a.components = 2;
        a.off = [](const P3& p) {
            return std::max(std::fabs(hypot2(p[0], p[1]) - 1), std::fabs(hypot2(p[1], p[2]) - 1));
        };
        a.component = [](const P3& p) { return p[0] * p[2] >= 0 ? 0 : 1; };
        a.param = [](const P3& p) { return wrap2pi(std::atan2(p[1], p[0])); };
        a.exceptional = {{0, 1, 0}, {0, -1, 0}};
        // The point (cos t, sin t, +-cos t) is at angle a = t on the first
        // cylinder and at b = pi - t (z = x) or b = t (z = -x) on the second,
        // whose parameterization is (y, z) = (sin b, -cos b); quarter k
        // covers angles [(2k - 1) pi/4, (2k + 1) pi/4].
        a.patches_at = [](int comp, long double t) {
            const auto quarter = [](long double angle) {
                return int(wrap2pi(angle + kPi / 4) / (kPi / 2)) % 4;
            };
            return std::pair<int, int>{quarter(t), 14 + quarter(comp == 0 ? kPi - t : t)};
        };
        a.diagnostic_patches = {{1, 15}, {3, 17}};
        a.samples = 4000;
        return a;
    }
    // The unit sphere drilled by x^2 + y^2 = 0.25: circles at z = +-sqrt(0.75).
    if (name == "sphere_cylinder") {
        Analytic a;
        a.name = name;
        a.components = 2;
        a.off = [](const P3& p) {
            return std::max(std::fabs(norm(p) - 1), std::fabs(hypot2(p[0], p[1]) - 0.5L));
        };
        a.component = [](const P3& p) { return p[2] > 0 ? 0 : 1; };
        a.param = [](const P3& p) { return wrap2pi(std::atan2(p[1], p[0])); };
        a.samples = 13000;
        return a;
    }
    // Torus R = 1, r = 0.3 cut by z = 0.125: circles of radius 1 +- sqrt(r^2 - c^2).
    if (name == "torus_box") {
        Analytic a;
        a.name = name;
        a.components = 2;
        a.off = [](const P3& p) {
            const long double rho = hypot2(p[0], p[1]);
            return std::max(std::fabs(p[2] - 0.125L), std::fabs(hypot2(rho - 1, p[2]) - 0.3L));
        };
        a.component = [](const P3& p) { return hypot2(p[0], p[1]) > 1 ? 0 : 1; };
        a.param = [](const P3& p) { return wrap2pi(std::atan2(p[1], p[0])); };
        a.samples = 13000;
        return a;
    }
    // The thin torus and the coaxial cylinder of radius 0.349: circles of
    // that radius at z = +-sqrt(0.018^2 - 0.009^2).
    if (name == "groove") {
        Analytic a;
        a.name = name;
        a.components = 2;
        const long double z = std::sqrt(0.018L * 0.018L - 0.009L * 0.009L);
        a.off = [=](const P3& p) {
            return std::max(std::fabs(hypot2(p[0], p[1]) - 0.349L), std::fabs(std::fabs(p[2]) - z));
        };
        a.component = [](const P3& p) { return p[2] > 0 ? 0 : 1; };
        a.param = [](const P3& p) { return wrap2pi(std::atan2(p[1], p[0])); };
        a.samples = 13000;
        return a;
    }
    // Cone (radius 1 - z/2) and the cylinder of radius 0.8: circles at
    // z = 0.4 (component 0) and z = 0 (component 1).
    if (name.rfind("cone_cylinder", 0) == 0) {
        Analytic a;
        a.name = name;
        a.components = 2;
        a.off = [](const P3& p) {
            return std::max(std::fabs(hypot2(p[0], p[1]) - 0.8L),
                            std::min(std::fabs(p[2] - 0.4L), std::fabs(p[2])));
        };
        a.component = [](const P3& p) { return p[2] > 0.2L ? 0 : 1; };
        a.param = [](const P3& p) { return wrap2pi(std::atan2(p[1], p[0])); };
        a.samples = 13000;
        return a;
    }
    // |p - c| = 0.4, c = (1, 0, 2), on the cylinder's boundary: the cap
    // (z = 2, rho <= 1) or the side (rho = 1, z <= 2). t is the angle about
    // the direction d = (-1, 0, -1)/sqrt 2 from c into the cylinder, with
    // e1 = Y and e2 = d x Y = (1, 0, -1)/sqrt 2: the piece of the ball inside
    // the cylinder is a lune about d, so t is monotone along its boundary.
    if (name.rfind("cylinder_cap", 0) == 0) {
        Analytic a;
        a.name = name;
        const P3 c{1, 0, 2};
        a.off = [=](const P3& p) {
            const long double rho = hypot2(p[0], p[1]);
            const long double on_cap = std::max(std::fabs(p[2] - 2), std::max(0.0L, rho - 1));
            const long double on_side = std::max(std::fabs(rho - 1), std::max(0.0L, p[2] - 2));
            return std::max(std::fabs(norm(sub(p, c)) - 0.4L), std::min(on_cap, on_side));
        };
        a.component = [](const P3&) { return 0; };
        const long double s = std::sqrt(0.5L);
        const P3 e1{0, 1, 0}, e2{s, 0, -s};
        a.param = [=](const P3& p) {
            const P3 q = sub(p, c);
            return wrap2pi(std::atan2(dot(q, e2), dot(q, e1)));
        };
        a.samples = 13000;
        if (name == "cylinder_cap_small") a.k = 1e-6L, a.samples = 2000;
        if (name == "cylinder_cap_large") a.k = 1e6L, a.samples = 2000;
        return a;
    }
    std::fprintf(stderr, "analytic.cpp: no scene named '%s'\n", name.c_str());
    std::abort();
}

const char* const kScenes[] = {"spheres",
                               "spheres_small",
                               "spheres_large",
                               "spheres_seam",
                               "sphere_pole",
                               "sphere_pole_near",
                               "cylinders",
                               "cylinders_small",
                               "cylinders_large",
                               "cylinders_tangent",
                               "sphere_cylinder",
                               "torus_box",
                               "cone_cylinder",
                               "cone_cylinder_aligned",
                               "cylinder_cap",
                               "cylinder_cap_seam",
                               "cylinder_cap_small",
                               "cylinder_cap_large",
                               "groove"};

} // namespace

const Analytic& analytic(const std::string& name) {
    static std::map<std::string, Analytic> cache;
    auto it = cache.find(name);
    if (it == cache.end()) it = cache.emplace(name, make(name)).first;
    return it->second;
}

long certified_samples() {
    long n = 0;
    for (const char* s : kScenes)
        if (analytic(s).expect == Expect::Certified) n += analytic(s).samples;
    return n;
}

} // namespace shapes::test
