// Linking a pair's accepted boxes into pieces of curve: crossings shared by
// neighbouring boxes are merged, each box's arcs join its crossings, and the
// arcs are walked into open or closed pieces (internal.hpp).
#include "internal.hpp"

#include <map>
#include <numeric>

namespace shapes::bake::detail {
// ---------------------------------------------------------------- linking

struct UnionFind {
    std::vector<int> p;
    explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
    int find(int x) {
        while (p[x] != x) x = p[x] = p[p[x]];
        return x;
    }
    void unite(int a, int b) { p[find(a)] = find(b); }
};

// The patch edges (non-periodic domain bounds) the crossing lies on, as
// faces of its box: bit 0 an edge of patch a (u0 or u1), bit 1 one of patch
// b (u2 or u3); both at a corner of the pair's domain.
int edge_mask(const PairBaker& pb, const Box& bx, const Crossing& c) {
    const Box& dom = pb.domain();
    int m = 0;
    for (int v = 0; v < 4; ++v) {
        if (pb.periodic(v)) continue;
        const bool lo = ((c.faces >> (2 * v)) & 1) && bx[v].lo == dom[v].lo;
        const bool hi = ((c.faces >> (2 * v + 1)) & 1) && bx[v].hi == dom[v].hi;
        if (lo || hi) m |= v < 2 ? 1 : 2;
    }
    return m;
}

// Merges crossings shared by neighbouring boxes (and across periodic seams)
// into nodes, builds the arcs of each box and chains them into pieces.
bool link_pair(PairBaker& pb, PairWork& w) {
    RoundingGuard rounding; // width() and mid() below expect FE_UPWARD
    struct Ref {
        int box, idx;
    };
    std::vector<Ref> refs;
    for (int b = 0; b < int(w.boxes.size()); ++b)
        for (int i = 0; i < int(w.boxes[b].crossings.size()); ++i) refs.push_back({b, i});
    auto cr = [&](const Ref& r) -> Crossing& { return w.boxes[r.box].crossings[r.idx]; };
    const Box& dom = pb.domain();
    // Crossings found from two sides of a face (or across a periodic seam,
    // where the hi plane is the lo plane) are one node: their certified boxes
    // overlap. Sorted by u0 and swept, so only near ones are compared.
    auto image = [&](const Crossing& c, int v) {
        // The crossing's box moved by one period in v, towards the domain.
        Box b = c.box;
        const double period = dom[v].hi - dom[v].lo;
        if (c.box[v].lo <= dom[v].lo)
            b[v] = Interval(b[v].lo + period, b[v].hi + period);
        else if (c.box[v].hi >= dom[v].hi)
            b[v] = Interval(b[v].lo - period, b[v].hi - period);
        return b;
    };
    // Boxes are compared with a hair of slack: the generated code evaluates
    // a seam at lo and at hi with different rounding (sin(2 pi) is not 0),
    // so the two certified roots of one crossing differ by a few ulps.
    std::array<double, 4> slack;
    for (int i = 0; i < 4; ++i) slack[i] = 1e-11 * std::fmax(1.0, width(dom[i]));
    auto overlap4 = [&](const Box& x, const Box& y) {
        for (int i = 0; i < 4; ++i)
            if (x[i].hi + slack[i] < y[i].lo || x[i].lo > y[i].hi + slack[i]) return false;
        return true;
    };
    UnionFind uf(refs.size());
    std::vector<std::pair<Box, int>> keyed; // each crossing and its periodic images
    for (int r = 0; r < int(refs.size()); ++r) {
        const Crossing& c = cr(refs[r]);
        keyed.push_back({c.box, r});
        for (int v = 0; v < 4; ++v)
            if (pb.periodic(v) && (c.box[v].lo <= dom[v].lo || c.box[v].hi >= dom[v].hi))
                keyed.push_back({image(c, v), r});
    }
    std::sort(keyed.begin(), keyed.end(),
              [](const auto& x, const auto& y) { return x.first[0].lo < y.first[0].lo; });
    for (size_t i = 0; i < keyed.size(); ++i)
        for (size_t j = i + 1;
             j < keyed.size() && keyed[j].first[0].lo <= keyed[i].first[0].hi + slack[0]; ++j)
            if (refs[keyed[i].second].box != refs[keyed[j].second].box &&
                overlap4(keyed[i].first, keyed[j].first))
                uf.unite(keyed[i].second, keyed[j].second);
    std::map<int, int> node_of_root;
    std::vector<int> node_size;
    std::vector<bool> node_boundary;
    for (int r = 0; r < int(refs.size()); ++r) {
        const int root = uf.find(r);
        auto [it, fresh] = node_of_root.try_emplace(root, int(node_size.size()));
        if (fresh) {
            node_size.push_back(0);
            node_boundary.push_back(false);
        }
        Crossing& c = cr(refs[r]);
        c.node = it->second;
        ++node_size[c.node];
        // On a patch edge: a face of the box that is a non-periodic domain bound.
        const Box& bx = w.boxes[refs[r].box].box;
        for (int v = 0; v < 4; ++v) {
            if (pb.periodic(v)) continue;
            if (((c.faces >> (2 * v)) & 1) && bx[v].lo == dom[v].lo) node_boundary[c.node] = true;
            if (((c.faces >> (2 * v + 1)) & 1) && bx[v].hi == dom[v].hi)
                node_boundary[c.node] = true;
        }
    }
    // Arcs: in a box the curve is a graph over any regular variable p, so its
    // crossings sorted by u_p pair up consecutively into arcs.
    std::vector<Arc> arcs;
    for (int b = 0; b < int(w.boxes.size()); ++b) {
        AcceptedBox& a = w.boxes[b];
        const int p = std::countr_zero(unsigned(a.mask));
        std::vector<int> order(a.crossings.size());
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(),
                  [&](int x, int y) { return a.crossings[x].point[p] < a.crossings[y].point[p]; });
        for (size_t i = 0; i + 1 < order.size(); i += 2)
            arcs.push_back({b, order[i], order[i + 1]});
    }
    const int nodes = int(node_size.size());
    std::vector<std::vector<std::pair<int, int>>> inc(nodes); // (arc, end)
    for (int i = 0; i < int(arcs.size()); ++i) {
        inc[w.boxes[arcs[i].box].crossings[arcs[i].c0].node].push_back({i, 0});
        inc[w.boxes[arcs[i].box].crossings[arcs[i].c1].node].push_back({i, 1});
    }
    for (int n = 0; n < nodes; ++n) {
        const size_t want = node_boundary[n] ? 1 : 2;
        if (inc[n].size() != want) {
            const Crossing* c = nullptr;
            for (auto& a : w.boxes)
                for (auto& x : a.crossings)
                    if (x.node == n) c = &x;
            pb.diagnose(c->box, "inconsistent crossings",
                        "a curve crossing was found by " + std::to_string(inc[n].size()) +
                            " arc(s) instead of " + std::to_string(want) +
                            "; this points at a near-tangency or a bake defect: separate the "
                            "surfaces or raise shapesc bake --max-depth");
            pb.mark_retryable();
            return false;
        }
    }
    // Chain arcs into pieces: open ones from boundary nodes first, then cycles.
    std::vector<bool> used(arcs.size(), false);
    auto walk = [&](int arc, int from_end, Piece& piece) {
        int a = arc, e = from_end;
        while (true) {
            used[a] = true;
            Arc x = arcs[a];
            if (e == 1) std::swap(x.c0, x.c1);
            piece.arcs.push_back(x);
            const int node = w.boxes[x.box].crossings[x.c1].node;
            int next = -1, next_end = 0;
            for (auto [na, ne] : inc[node])
                if (na != a) next = na, next_end = ne;
            if (next < 0 || used[next]) {
                piece.closed = next >= 0;
                return;
            }
            a = next;
            e = next_end;
        }
    };
    for (int n = 0; n < nodes; ++n)
        if (node_boundary[n] && !used[inc[n][0].first]) {
            Piece p;
            p.pair = w.k;
            walk(inc[n][0].first, inc[n][0].second, p);
            w.pieces.push_back(std::move(p));
        }
    for (int i = 0; i < int(arcs.size()); ++i)
        if (!used[i]) {
            Piece p;
            p.pair = w.k;
            walk(i, 0, p);
            w.pieces.push_back(std::move(p));
        }
    return true;
}

} // namespace shapes::bake::detail
