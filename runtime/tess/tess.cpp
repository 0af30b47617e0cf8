// Static domain triangles and their cutting into sampling triangles (by a
// per-patch count k for untrimmed patches, by the edge rule for the patches
// of CSG objects, trimmed or whole); the instance meshes. See shapes/tess.hpp
// for the invariants.
#include "shapes/tess.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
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

std::vector<std::array<float, 3>> instance_mesh_nn1(int n) {
    if (n < 1) n = 1;
    std::vector<std::array<float, 3>> v;
    v.reserve(size_t(3) * size_t(2 * n - 1));
    // Row i: P_i = (i/n along 0-1), Q_i = (i/n along 0-2), with the NNN
    // mesh's own weights on those edges (its bary(i, 0) and bary(0, i)).
    auto p = [n](int i) {
        return std::array<float, 3>{float(n - i) / float(n), float(i) / float(n),
                                    float(0) / float(n)};
    };
    auto q = [n](int i) {
        return std::array<float, 3>{float(n - i) / float(n), float(0) / float(n),
                                    float(i) / float(n)};
    };
    v.push_back(p(0));
    v.push_back(p(1));
    v.push_back(q(1));
    for (int i = 1; i < n; ++i) {
        v.push_back(p(i));
        v.push_back(p(i + 1));
        v.push_back(q(i + 1));
        v.push_back(p(i));
        v.push_back(q(i + 1));
        v.push_back(q(i));
    }
    return v;
}

// --- Spans and the edge rule -------------------------------------------------

int span_segments(const std::array<double, 4>& a, const std::array<double, 4>& b, double curve_edge,
                  int max_m) {
    if (max_m < 1) max_m = 1;
    if (!(curve_edge > 0) || !std::isfinite(curve_edge)) return 1;
    const double chord =
        std::max(std::hypot(b[0] - a[0], b[1] - a[1]), std::hypot(b[2] - a[2], b[3] - a[3]));
    if (!std::isfinite(chord)) return 1;
    const double m = std::ceil(chord / curve_edge);
    return m < 1 ? 1 : m > max_m ? max_m : int(m);
}

double span_parameter(const trim::Span& s, int j, int m) {
    if (j <= 0) return s.t0;
    if (j >= m) return s.t1;
    return s.t0 + (s.t1 - s.t0) * (double(j) / double(m));
}

// Both are symmetric in a and b: b - a is -(a - b) exactly, and 0.5 x is
// exact (but for subnormals), so even a contracted 0.5 a + 0.5 b would round
// alike; the library builds with -ffp-contract=off all the same.
double edge_length(const std::array<double, 2>& a, const std::array<double, 2>& b) {
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    return std::sqrt(dx * dx + dy * dy);
}
std::array<double, 2> edge_midpoint(const std::array<double, 2>& a,
                                    const std::array<double, 2>& b) {
    return {0.5 * a[0] + 0.5 * b[0], 0.5 * a[1] + 0.5 * b[1]};
}

namespace {

// A corner of a triangle being cut: its domain point and, for a curve
// point, its 3D point.
struct Corner {
    std::array<double, 2> uv{};
    bool curve = false;
    std::array<double, 3> q{};
};

// A triangle being cut, counter-clockwise; curve_edge k >= 0: its edge
// c[k]-c[(k + 1) % 3] is a curve edge, never cut.
struct Piece {
    std::array<Corner, 3> c;
    int curve_edge = -1;
};

double length(const Corner& a, const Corner& b) {
    return edge_length(a.uv, b.uv);
}
Corner midpoint(const Corner& a, const Corner& b) {
    Corner m;
    m.uv = edge_midpoint(a.uv, b.uv);
    return m;
}

bool finite(const Corner& c) {
    return std::isfinite(c.uv[0]) && std::isfinite(c.uv[1]);
}

// Piece t with its corners renamed so that old corner r is corner 0.
Piece rotated(const Piece& t, int r) {
    Piece o;
    for (int i = 0; i < 3; ++i) o.c[size_t(i)] = t.c[size_t((i + r) % 3)];
    o.curve_edge = t.curve_edge < 0 ? -1 : (t.curve_edge - r + 3) % 3;
    return o;
}

Piece piece(const Corner& a, const Corner& b, const Corner& c, int curve_edge = -1) {
    return Piece{{a, b, c}, curve_edge};
}

class Cutter {
  public:
    Cutter(int32_t patch, bool flip, double edge, size_t max_triangles, TrimmedInstances& out)
        : patch_(patch), flip_(flip),
          edge_(edge > 0 ? edge : std::numeric_limits<double>::infinity()), max_(max_triangles),
          out_(out), ok_(edge > 0) {}

    void cut(const Piece& t, int depth = 0) {
        if (full_) return;
        bool c[3];
        int n = 0;
        for (int e = 0; e < 3; ++e) {
            c[e] = e != t.curve_edge && length(t.c[size_t(e)], t.c[size_t((e + 1) % 3)]) > edge_;
            n += c[e];
        }
        if (n > 0 && depth >= kMaxCutDepth) {
            if (std::getenv("SHAPES_TESS_DEBUG"))
                std::fprintf(stderr, "tess: depth cap: (%g %g) (%g %g) (%g %g) curve edge %d\n",
                             t.c[0].uv[0], t.c[0].uv[1], t.c[1].uv[0], t.c[1].uv[1], t.c[2].uv[0],
                             t.c[2].uv[1], t.curve_edge);
            ok_ = false;
            n = 0;
        }
        if (n == 0) return emit(t);
        if (n == 1) {
            // Cut edge 0-1 at m: (0, m, 2) and (m, 1, 2).
            const Piece r = rotated(t, c[0] ? 0 : c[1] ? 1 : 2);
            const Corner m = midpoint(r.c[0], r.c[1]);
            cut(piece(r.c[0], m, r.c[2], r.curve_edge == 2 ? 2 : -1), depth + 1);
            cut(piece(m, r.c[1], r.c[2], r.curve_edge == 1 ? 1 : -1), depth + 1);
        } else if (n == 2) {
            // Edge 2-0 whole, 0-1 cut at m01 and 1-2 at m12: the corner
            // triangle (m01, 1, m12) and the quad (0, m01, m12, 2) over its
            // shorter diagonal.
            const Piece r = rotated(t, !c[0] ? 1 : !c[1] ? 2 : 0);
            const Corner m01 = midpoint(r.c[0], r.c[1]), m12 = midpoint(r.c[1], r.c[2]);
            const int keep = r.curve_edge == 2 ? 2 : -1;
            cut(piece(m01, r.c[1], m12), depth + 1);
            if (length(r.c[0], m12) <= length(m01, r.c[2])) {
                cut(piece(r.c[0], m01, m12), depth + 1);
                cut(piece(r.c[0], m12, r.c[2], keep), depth + 1);
            } else {
                cut(piece(r.c[0], m01, r.c[2], keep), depth + 1);
                cut(piece(m01, m12, r.c[2]), depth + 1);
            }
        } else {
            const Corner m01 = midpoint(t.c[0], t.c[1]), m12 = midpoint(t.c[1], t.c[2]),
                         m20 = midpoint(t.c[2], t.c[0]);
            cut(piece(t.c[0], m01, m20), depth + 1);
            cut(piece(m01, t.c[1], m12), depth + 1);
            cut(piece(m20, m12, t.c[2]), depth + 1);
            cut(piece(m01, m12, m20), depth + 1);
        }
    }

    void set_flip(bool flip) { flip_ = flip; }
    void fail() { ok_ = false; }
    bool ok() const { return ok_; }

  private:
    void emit(const Piece& t) {
        if (emitted_ >= max_) {
            full_ = true;
            ok_ = false;
            return;
        }
        ++emitted_;
        // A whole curve edge goes to corners 1-2: old corner k + 2 first.
        const Piece r = t.curve_edge < 0 ? t : rotated(t, (t.curve_edge + 2) % 3);
        ExplicitTriangle x;
        for (int v = 0; v < 3; ++v) {
            const Corner& c = r.c[size_t(v)];
            for (int e = 0; e < 2; ++e) x.t.p[v][e] = float(c.uv[size_t(e)]);
            if (c.curve) {
                x.mask |= 1u << v;
                for (int e = 0; e < 3; ++e) x.q[v][e] = float(c.q[size_t(e)]);
            }
        }
        x.t.patch = patch_;
        x.flip = flip_ ? 1 : 0;
        (t.curve_edge < 0 ? out_.nnn : out_.nn1).push_back(x);
    }

    int32_t patch_;
    bool flip_;
    double edge_;
    size_t max_, emitted_ = 0;
    TrimmedInstances& out_;
    bool ok_, full_ = false;
};

} // namespace

bool subdivide_trimmed(const trim::TrimSet& ts, const trim::PatchTrim& pt,
                       const std::vector<SpanPoints>& points, double edge, TrimmedInstances& out,
                       size_t max_triangles) {
    if (pt.state != trim::State::trimmed) return true;
    if (size_t(pt.first_vertex) + pt.vertex_count > ts.vertices.size() ||
        size_t(pt.first_triangle) + pt.triangle_count > ts.triangles.size())
        return false;
    Cutter cutter(int32_t(pt.patch), false, edge, max_triangles, out);
    // The corner at static vertex v (patch-relative), or false.
    auto vertex = [&](uint32_t v, Corner& c) {
        if (v >= pt.vertex_count) return false;
        const trim::Vertex& s = ts.vertices[size_t(pt.first_vertex) + v];
        c.uv = s.uv;
        c.curve = s.curve_vertex != trim::none;
        if (c.curve) {
            if (s.curve_vertex >= ts.curve_vertices.size()) return false;
            c.q = ts.curve_vertices[s.curve_vertex].p;
        }
        return finite(c);
    };
    for (uint32_t i = 0; i < pt.triangle_count; ++i) {
        const trim::Triangle& t = ts.triangles[size_t(pt.first_triangle) + i];
        cutter.set_flip(t.flip);
        Corner c[3];
        if (!vertex(t.v[0], c[0]) || !vertex(t.v[1], c[1]) || !vertex(t.v[2], c[2])) {
            cutter.fail();
            continue;
        }
        if (t.span == trim::none) {
            cutter.cut(piece(c[0], c[1], c[2]));
            continue;
        }
        if (t.span >= ts.spans.size() || t.span >= points.size() || t.side > 1) {
            cutter.fail();
            continue;
        }
        const SpanPoints& sp = points[t.span];
        if (sp.u.size() < 2 || sp.u.size() != sp.p.size()) {
            cutter.fail();
            continue;
        }
        const size_t m = sp.u.size() - 1;
        // Fan point j, from v[1] (j = 0) to v[2] (j = m).
        auto fan = [&](size_t j) {
            if (j == 0) return c[1];
            if (j == m) return c[2];
            const size_t k = t.forward ? j : m - j;
            Corner q;
            q.uv = {sp.u[k][2 * size_t(t.side)], sp.u[k][2 * size_t(t.side) + 1]};
            q.curve = true;
            q.q = sp.p[k];
            return q;
        };
        Corner prev = fan(0);
        for (size_t j = 0; j < m; ++j) {
            const Corner next = fan(j + 1);
            if (finite(next) && finite(prev))
                cutter.cut(piece(c[0], prev, next, 1));
            else
                cutter.fail();
            prev = next;
        }
    }
    return cutter.ok();
}

bool subdivide_whole(const StaticMesh& m, double edge, bool flip, TrimmedInstances& out,
                     size_t max_triangles) {
    Cutter cutter(m.patch, flip, edge, max_triangles, out);
    for (const StaticTriangle& t : m.triangles) {
        Corner c[3];
        bool good = true;
        for (int v = 0; v < 3; ++v) {
            good = good && t.v[size_t(v)] < m.vertices.size();
            if (good) c[v].uv = m.vertices[t.v[size_t(v)]];
            good = good && finite(c[v]);
        }
        if (good)
            cutter.cut(piece(c[0], c[1], c[2]));
        else
            cutter.fail();
    }
    return cutter.ok();
}

uint64_t triangle_count(const std::vector<StaticMesh>& meshes, double edge, int n) {
    uint64_t t = 0;
    for (const StaticMesh& m : meshes) {
        const uint64_t k = uint64_t(cut_count(m, edge));
        t += uint64_t(m.triangles.size()) * k * k;
    }
    return t * uint64_t(n < 1 ? 1 : n) * uint64_t(n < 1 ? 1 : n);
}

EdgeReport check_edges(const std::vector<float>& soup, int stride,
                       const std::vector<std::array<float, 3>>* curve_points) {
    EdgeReport r;
    if (stride < 3) return r;
    using Key = std::array<uint32_t, 3>;
    auto bits = [](const float* p) {
        Key k;
        for (int c = 0; c < 3; ++c)
            k[size_t(c)] = std::bit_cast<uint32_t>(p[c] == 0.0f ? 0.0f : p[c]);
        return k;
    };
    auto key = [&](size_t v) { return bits(&soup[v * size_t(stride)]); };
    std::vector<Key> on_curve;
    if (curve_points) {
        for (const auto& p : *curve_points) on_curve.push_back(bits(p.data()));
        std::sort(on_curve.begin(), on_curve.end());
    }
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
        if (n == 1) {
            ++r.open;
            if (curve_points && std::binary_search(on_curve.begin(), on_curve.end(), e[0]) &&
                std::binary_search(on_curve.begin(), on_curve.end(), e[1]))
                ++r.open_on_curves;
            if (r.open_samples.size() < 8) {
                std::array<float, 6> s{};
                for (int c = 0; c < 3; ++c) {
                    s[size_t(c)] = std::bit_cast<float>(e[0][size_t(c)]);
                    s[size_t(3 + c)] = std::bit_cast<float>(e[1][size_t(c)]);
                }
                r.open_samples.push_back(s);
            }
        }
        if (n > 2) ++r.overshared;
    }
    std::sort(r.open_samples.begin(), r.open_samples.end());
    return r;
}

} // namespace shapes::tess
