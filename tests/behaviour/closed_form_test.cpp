// Generated C++ point code of the stdlib primitives against their closed
// forms: every sampled point lies on the primitive's implicit surface, and the
// normal points out of the solid.
#include "model.hpp"
#include "primitives.hpp"

#include <functional>
#include <map>

namespace gen = shapes_gen::prims;
using shapes::test::model;

namespace {

struct Closed {
    // Distance-like residual of P from the surface (0 on it).
    std::function<double(double, double, double)> residual;
    // A point inside the solid near P, so that N . (P - inner) > 0 is outward.
    std::function<std::array<double, 3>(double, double, double)> inner;
};

const std::map<std::string, Closed>& closed_forms() {
    static const std::map<std::string, Closed> m{
        {"sphere_o",
         {[](double x, double y, double z) { return std::sqrt(x * x + y * y + z * z) - 0.7; },
          [](double, double, double) {
              return std::array<double, 3>{0, 0, 0};
          }}},
        {"cubesphere_o",
         {[](double x, double y, double z) { return std::sqrt(x * x + y * y + z * z) - 0.7; },
          [](double, double, double) {
              return std::array<double, 3>{0, 0, 0};
          }}},
        {"cylinder_o",
         {[](double x, double y, double z) {
              double r = std::sqrt(x * x + y * y);
              double side = std::fabs(r - 0.5) + std::max(0.0, -z) + std::max(0.0, z - 1.2);
              double cap = std::min(std::fabs(z), std::fabs(z - 1.2)) + std::max(0.0, r - 0.5);
              return std::min(side, cap);
          },
          [](double, double, double) {
              return std::array<double, 3>{0, 0, 0.6};
          }}},
        {"cone_o",
         {[](double x, double y, double z) {
              double r = std::sqrt(x * x + y * y);
              double side =
                  std::fabs(r - 0.6 * (1 - z)) + std::max(0.0, -z) + std::max(0.0, z - 1.0);
              double base = std::fabs(z) + std::max(0.0, r - 0.6);
              return std::min(side, base);
          },
          [](double, double, double) {
              return std::array<double, 3>{0, 0, 0.25};
          }}},
        {"torus_o",
         {[](double x, double y, double z) {
              double w = std::sqrt(x * x + y * y) - 1.0;
              return std::sqrt(w * w + z * z) - 0.3;
          },
          [](double x, double y, double) {
              double r = std::sqrt(x * x + y * y);
              return std::array<double, 3>{x / r, y / r, 0};
          }}},
        {"box_o",
         {[](double x, double y, double z) {
              // On the surface of [-0.4,0.4] x [-0.3,0.3] x [0,0.4]: inside the box and on a face.
              double out = std::max({std::fabs(x) - 0.4, std::fabs(y) - 0.3, -z, z - 0.4});
              double face = std::min({std::fabs(std::fabs(x) - 0.4), std::fabs(std::fabs(y) - 0.3),
                                      std::fabs(z), std::fabs(z - 0.4)});
              return std::max(out, 0.0) + face;
          },
          [](double, double, double) {
              return std::array<double, 3>{0, 0, 0.2};
          }}},
    };
    return m;
}

} // namespace

TEST(ClosedForm, PrimitivesLieOnTheirSurfacesWithOutwardNormals) {
    ASSERT_TRUE(model().ok) << model().errors;
    std::map<std::string, int> count;
    for (int i = 0; i < gen::patch_count; ++i)
        count[shapes::test::object_of(gen::patches[i].name)]++;
    std::map<std::string, int> seen;
    std::mt19937_64 rng(7);
    int checked = 0;
    for (int i = 0; i < gen::patch_count; ++i) {
        const auto& p = gen::patches[i];
        const std::string obj = shapes::test::object_of(p.name);
        const int k = seen[obj]++;
        auto it = closed_forms().find(obj);
        if (it == closed_forms().end()) continue;
        // The second half of an object's patches is the copy moved by (3, 0, 0).
        const double dx = k < count[obj] / 2 ? 0.0 : 3.0;
        for (int s = 0; s < 200; ++s) {
            double u = shapes::test::inside(rng, p.u_lo, p.u_hi, 1e-3);
            double v = shapes::test::inside(rng, p.v_lo, p.v_hi, 1e-3);
            double P[3], N[3];
            p.eval(u, v, P);
            p.normal(u, v, N);
            const double x = P[0] - dx, y = P[1], z = P[2];
            EXPECT_NEAR(it->second.residual(x, y, z), 0.0, 1e-14)
                << p.name << " at " << u << "," << v;
            auto c = it->second.inner(x, y, z);
            double out = N[0] * (x - c[0]) + N[1] * (y - c[1]) + N[2] * (z - c[2]);
            EXPECT_GT(out, 0.0) << p.name << " normal points inward at " << u << "," << v;
            ++checked;
        }
    }
    EXPECT_GE(checked, 200 * 2 * 6);
}
