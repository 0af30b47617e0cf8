// Static domain triangles and their cutting into sampling triangles; the
// instance meshes. See shapes/tess.hpp for the invariants.
#include "shapes/tess.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <unordered_map>

namespace shapes::tess {

StaticMesh untrimmed(int patch, const PatchDomain& d) {
    StaticMesh m;
    m.patch = patch;
    // Opposite edges run the same way from their lower-indexed vertex (0-1
    // and 2-3 from u = lo, 0-2 and 1-3 from v = lo), so the two edges of a
    // periodic parameter's seam are cut at the same bits of the other one.
    m.vertices = {{d.lo[0], d.lo[1]}, {d.hi[0], d.lo[1]}, {d.lo[0], d.hi[1]}, {d.hi[0], d.hi[1]}};
    m.triangles = {StaticTriangle{{0, 1, 3}}, StaticTriangle{{0, 3, 2}}};
    return m;
}

int cut_count(const StaticMesh& m, double edge, int max_k) {
    double longest = 0;
    for (const StaticTriangle& t : m.triangles)
        for (int e = 0; e < 3; ++e) {
            const auto& a = m.vertices[t.v[e]];
            const auto& b = m.vertices[t.v[(e + 1) % 3]];
            longest = std::max(longest, std::hypot(b[0] - a[0], b[1] - a[1]));
        }
    if (!(edge > 0) || !std::isfinite(longest)) return 1;
    const double k = std::ceil(longest / edge);
    return k < 1 ? 1 : k > max_k ? max_k : int(k);
}

namespace {

// The point m / k of the way along static edge (x, y), from its
// lower-indexed vertex whichever way it is asked.
std::array<double, 2> edge_point(const StaticMesh& s, uint32_t x, uint32_t y, int m, int k) {
    if (x > y) {
        std::swap(x, y);
        m = k - m;
    }
    const auto& a = s.vertices[x];
    const auto& b = s.vertices[y];
    if (m == 0) return a;
    if (m == k) return b;
    const double t = double(m) / double(k);
    return {a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t};
}

} // namespace

void subdivide(const StaticMesh& s, int k, std::vector<SamplingTriangle>& out) {
    if (k < 1) k = 1;
    for (const StaticTriangle& t : s.triangles) {
        const uint32_t a = t.v[0], b = t.v[1], c = t.v[2];
        const auto& A = s.vertices[a];
        const auto& B = s.vertices[b];
        const auto& C = s.vertices[c];
        // Grid point (i, j): A + i/k (B - A) + j/k (C - A).
        auto point = [&](int i, int j) -> std::array<double, 2> {
            if (j == 0) return edge_point(s, a, b, i, k);
            if (i == 0) return edge_point(s, a, c, j, k);
            if (i + j == k) return edge_point(s, b, c, j, k);
            const double fi = double(i) / k, fj = double(j) / k;
            return {A[0] + (B[0] - A[0]) * fi + (C[0] - A[0]) * fj,
                    A[1] + (B[1] - A[1]) * fi + (C[1] - A[1]) * fj};
        };
        auto emit = [&](std::array<double, 2> p, std::array<double, 2> q, std::array<double, 2> r) {
            SamplingTriangle st;
            const std::array<double, 2>* c3[3] = {&p, &q, &r};
            for (int v = 0; v < 3; ++v)
                for (int e = 0; e < 2; ++e) st.p[v][e] = float((*c3[v])[e]);
            st.patch = s.patch;
            out.push_back(st);
        };
        for (int j = 0; j < k; ++j)
            for (int i = 0; i + j < k; ++i) {
                emit(point(i, j), point(i + 1, j), point(i, j + 1));
                if (i + j + 1 < k) emit(point(i + 1, j), point(i + 1, j + 1), point(i, j + 1));
            }
    }
}

std::vector<std::array<float, 3>> instance_mesh_nnn(int n) {
    if (n < 1) n = 1;
    std::vector<std::array<float, 3>> v;
    v.reserve(size_t(3) * n * n);
    // Vertex (i, j): weights ((n - i - j) / n, i / n, j / n), each the
    // correctly rounded quotient of two integers.
    auto bary = [n](int i, int j) {
        return std::array<float, 3>{float(n - i - j) / float(n), float(i) / float(n),
                                    float(j) / float(n)};
    };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i + j < n; ++i) {
            v.push_back(bary(i, j));
            v.push_back(bary(i + 1, j));
            v.push_back(bary(i, j + 1));
            if (i + j + 1 < n) {
                v.push_back(bary(i + 1, j));
                v.push_back(bary(i + 1, j + 1));
                v.push_back(bary(i, j + 1));
            }
        }
    return v;
}

uint64_t triangle_count(const std::vector<StaticMesh>& meshes, double edge, int n) {
    uint64_t t = 0;
    for (const StaticMesh& m : meshes) {
        const uint64_t k = uint64_t(cut_count(m, edge));
        t += uint64_t(m.triangles.size()) * k * k;
    }
    return t * uint64_t(n < 1 ? 1 : n) * uint64_t(n < 1 ? 1 : n);
}

EdgeReport check_edges(const std::vector<float>& soup, int stride) {
    EdgeReport r;
    if (stride < 3) return r;
    using Key = std::array<uint32_t, 3>;
    auto key = [&](size_t v) {
        Key k;
        for (int c = 0; c < 3; ++c) {
            const float x = soup[v * size_t(stride) + size_t(c)];
            k[c] = std::bit_cast<uint32_t>(x == 0.0f ? 0.0f : x);
        }
        return k;
    };
    struct Hash {
        size_t operator()(const std::array<Key, 2>& e) const {
            uint64_t h = 1469598103934665603ull;
            for (const Key& k : e)
                for (uint32_t x : k) h = (h ^ x) * 1099511628211ull;
            return size_t(h);
        }
    };
    std::unordered_map<std::array<Key, 2>, uint32_t, Hash> count;
    const size_t vertices = soup.size() / size_t(stride);
    r.triangles = vertices / 3;
    count.reserve(size_t(r.triangles) * 2);
    for (size_t t = 0; t < r.triangles; ++t)
        for (int e = 0; e < 3; ++e) {
            Key a = key(3 * t + size_t(e)), b = key(3 * t + size_t((e + 1) % 3));
            if (a == b) {
                ++r.degenerate;
                continue;
            }
            if (b < a) std::swap(a, b);
            ++count[{a, b}];
        }
    r.edges = count.size();
    for (const auto& [e, n] : count) {
        if (n == 1) ++r.open;
        if (n > 2) ++r.overshared;
    }
    return r;
}

} // namespace shapes::tess
