// The bake (shapes/bake.hpp): certified intersection curves for the CSG
// pairs of an object. The stages follow the paper's section 4; what the
// paper leaves open is decided here, each decision with its reason:
//
//  - Condition 6 is tested as regularity of the interval matrix D_{-u_i}F
//    (ivla.hpp: ||I - C A|| < 1 with C the midpoint inverse). It implies the
//    paper's 0 not in Det over the box and rejects far fewer regular boxes.
//  - Boxes are split on the side with the largest 3D extent, width(u_j)
//    times the largest |dF/du_j| over the box: that is the side whose
//    halving shrinks F's enclosure most, which is what conditions 5 and 6
//    need (halving the widest parameter side wastes splits on an angle that
//    moves a point less than a short radius does). Split points are jittered
//    around the midpoint (deterministically) so that curves through
//    symmetric points (theta = pi/2, alpha = 0) do not run along box faces
//    and edges, where face searches never terminate.
//  - Face crossings are found by Krawczyk's operator with epsilon inflation,
//    which certifies a unique crossing in a box even where a variable enters
//    F linearly (its image is then a point, strictly inside the face).
//  - A box whose faces cannot be resolved, or whose crossing count is odd,
//    is split again and its children re-examined, within the box budget.
//  - Convergence regions (section 4.2): the paper's test asks the proven
//    Newton image to lie inside the parameterization boxes (inParamBox),
//    which fragments regions wherever one ends on a dependent variable's
//    face. Here the Newton limit (it lies in P0, the Kantorovich box of the
//    last image) is shown to be the curve point g(c) by the first of three
//    tests that holds (regions.cpp, prove): P0 lies in every run box whose
//    arc's u_p range meets the sub-interval (each is regular in u_p, so
//    F(c, .) has one root in it, and g(c) is in one of them); or the step's
//    own constants leave one root in P0 (beta M sup |xi - x0| < 1) and G, a
//    Krawczyk enclosure of the curve over the sub-interval, lies in P0; or
//    D_{-u_p}F is regular over S = hull(P0, G), which makes F(c, .)
//    injective on the convex S (mean value theorem). When P0 is much wider
//    than the curve, Krawczyk's operator on P0 (which keeps every root in
//    it) shrinks it for the last test first. Neither inParamBox nor these
//    need the proven box inside a single parameterization box's faces.
//  - The Newton images that the proof walks through are bounded twice: the
//    paper's D - h, and the mean value form N(m) + N_x (D - m) of the
//    Newton map, |N_x| <= beta M |h|, which shrinks by about K per step where
//    D - h grows by the width of h. After the first step F at the iterates
//    is also cut to the Taylor bound 1/2 |d2F| |h|^2 of the step before,
//    which is second order where the interval value over a box of iterates
//    is first order. Without both, a start point far from part of its region
//    could only be proven over pieces 2^-16 of the region long. F over the
//    step's box is also taken in mean value form F(m) + J (box - m).
//  - Jacobians: where the natural interval Jacobian over a box is not
//    regular, its mean value form J(m) + H (box - m) (H the second
//    derivatives) is intersected with it. The generated code writes profile
//    segments in Bernstein form, whose natural enclosure carries each
//    control value's magnitude: a nearly flat face's slope is enclosed as if
//    it were steep.
//  - Scale: F is multiplied by 2^-e, with 2^e the object's size rounded to a
//    power of two, which is exact; every tolerance is then relative to the
//    object's size.
#include <map>
#include <memory>
#include <numeric>
#include <random>

#include "internal.hpp"

namespace shapes::bake {

namespace {

using namespace detail;

// ---------------------------------------------------------------- object

// Interval bounds of patches on grids of n x n cells whose lines are jittered
// off the symmetric values. Only the bounds are stored, in one array (its
// first touch was most of stage 1's time with a vector of full cells per
// patch); a cell's parameter intervals are read off its patch's grid lines.
class Cells {
  public:
    static constexpr int n = 8;
    using Bound = std::array<Interval, 3>;
    explicit Cells(size_t patches) : slot_(patches, -1) {}
    bool has(int patch) const { return slot_[patch] >= 0; }
    void reserve(size_t patches) {
        lines_.reserve(patches);
        bounds_.reserve(patches * n * n);
    }
    // The patch's grid lines.
    struct Lines {
        std::array<double, n + 1> u, v;
    };
    static Lines lines(const Module& m, int patch) {
        const PatchDesc& d = m.patches[patch];
        Lines l;
        for (int i = 0; i <= n; ++i) {
            const double t = (i == 0 || i == n)
                                 ? double(i) / n
                                 : (i + 0.2 * jitter(Box{Interval(i), Interval(patch)}, 5)) / n;
            l.u[i] = i == n ? d.hi[0] : d.lo[0] + (d.hi[0] - d.lo[0]) * t;
            l.v[i] = i == n ? d.hi[1] : d.lo[1] + (d.hi[1] - d.lo[1]) * t;
        }
        return l;
    }
    // The hull of the bounds of the patch on a coarser grid, c x c cells of
    // every other line.
    static constexpr int c = n / 2;
    static Bound coarse(const Module& m, int patch, const Lines& l) {
        Bound h{};
        for (int i = 0; i < c; ++i)
            for (int j = 0; j < c; ++j) {
                Interval P[3];
                m.kernels.patch_eval_iv(patch, Interval(l.u[i * n / c], l.u[(i + 1) * n / c]),
                                        Interval(l.v[j * n / c], l.v[(j + 1) * n / c]), P);
                for (int k = 0; k < 3; ++k) h[k] = i + j == 0 ? P[k] : hull(h[k], P[k]);
            }
        return h;
    }
    // Bounds the patch's cells (once), row by row in u.
    void add(const Module& m, int patch, const Lines& l) {
        if (has(patch)) return;
        RoundingGuard rounding;
        slot_[patch] = int(lines_.size());
        lines_.push_back(l);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                Interval P[3];
                m.kernels.patch_eval_iv(patch, Interval(l.u[i], l.u[i + 1]),
                                        Interval(l.v[j], l.v[j + 1]), P);
                bounds_.push_back({P[0], P[1], P[2]});
            }
    }
    // Cell c of a patch: 0 <= c < n * n.
    const Bound& bound(int patch, int c) const { return bounds_[size_t(slot_[patch]) * n * n + c]; }
    Interval u(int patch, int c) const {
        const Lines& l = lines_[slot_[patch]];
        return Interval(l.u[c / n], l.u[c / n + 1]);
    }
    Interval v(int patch, int c) const {
        const Lines& l = lines_[slot_[patch]];
        return Interval(l.v[c % n], l.v[c % n + 1]);
    }
    const std::vector<Bound>& all() const { return bounds_; }

  private:
    std::vector<int> slot_; // by patch; -1: no cells
    std::vector<Lines> lines_;
    std::vector<Bound> bounds_;
};

bool overlap(const std::array<Interval, 3>& a, const std::array<Interval, 3>& b) {
    for (int i = 0; i < 3; ++i)
        if (!(a[i].hi >= b[i].lo && a[i].lo <= b[i].hi)) {
            if (!is_nan(a[i]) && !is_nan(b[i])) return false;
        }
    return true;
}

// An adapter for curve_eval over the module's point kernels.
struct ModuleKernel {
    const Module* m;
    void fj(uint32_t pair, const double* u, double* F, double (*J)[4]) const {
        m->kernels.pair_FJ(int(pair), u, F, J);
    }
    void point(uint32_t pair, const double* u, double* P) const {
        m->kernels.patch_eval(m->pairs[pair].a, u[0], u[1], P);
    }
};

// Cross-pair linking: an open end of a piece on an edge of patch a (or b)
// continues in a piece of the pair with the neighbouring patch of the same
// solid, at the same 3D point.
void link_pieces(const Module& m, std::vector<PairWork>& works, double tol) {
    struct End {
        int work, piece, end;
    };
    std::vector<End> ends;
    for (int w = 0; w < int(works.size()); ++w)
        for (int p = 0; p < int(works[w].pieces.size()); ++p) {
            const Piece& pc = works[w].pieces[p];
            if (pc.closed) continue;
            for (int e = 0; e < 2; ++e)
                if (pc.end_edges[e] != 0) ends.push_back({w, p, e});
        }
    if (debugging())
        for (const End& e : ends) {
            const Piece& pc = works[e.work].pieces[e.piece];
            std::fprintf(stderr,
                         "bake: open end pair %d piece %d end %d var %d at (%.12g, %.12g, %.12g)\n",
                         works[e.work].k, e.piece, e.end, pc.end_edges[e.end],
                         pc.end_point[e.end][0], pc.end_point[e.end][1], pc.end_point[e.end][2]);
        }
    // Candidates by their x coordinate: an end farther than tol in x is
    // farther than tol (the distance below is the max norm), so each end
    // looks only at the ends within tol of its x, not at all of them
    // (quadratic: 10^4 pieces made 4 * 10^8 tests). Ties still go to the
    // lowest index, as in the full scan, which runs where a coordinate is
    // not finite (fmax ignores a NaN coordinate there).
    auto x_of = [&](size_t i) {
        return works[ends[i].work].pieces[ends[i].piece].end_point[ends[i].end][0];
    };
    bool finite_ends = true;
    for (size_t i = 0; i < ends.size() && finite_ends; ++i)
        for (double c : works[ends[i].work].pieces[ends[i].piece].end_point[ends[i].end])
            finite_ends &= std::isfinite(c);
    std::vector<size_t> by_x(ends.size());
    std::iota(by_x.begin(), by_x.end(), size_t(0));
    if (finite_ends)
        std::sort(by_x.begin(), by_x.end(), [&](size_t a, size_t b) {
            return x_of(a) < x_of(b) || (x_of(a) == x_of(b) && a < b);
        });
    std::vector<size_t> near;
    for (size_t i = 0; i < ends.size(); ++i) {
        Piece& A = works[ends[i].work].pieces[ends[i].piece];
        if (A.link[ends[i].end] >= 0) continue;
        const PairDesc& pa = m.pairs[works[ends[i].work].k];
        const int ma = A.end_edges[ends[i].end];
        int best = -1;
        double best_d = tol;
        near.clear();
        if (finite_ends) {
            const double xi = x_of(i);
            auto it = std::lower_bound(by_x.begin(), by_x.end(), xi - tol,
                                       [&](size_t a, double v) { return x_of(a) < v; });
            for (; it != by_x.end() && x_of(*it) <= xi + tol; ++it) near.push_back(*it);
            std::sort(near.begin(), near.end());
        } else {
            near = by_x;
        }
        for (size_t j : near) {
            if (j == i) continue;
            Piece& B = works[ends[j].work].pieces[ends[j].piece];
            if (B.link[ends[j].end] >= 0) continue;
            const PairDesc& pb = m.pairs[works[ends[j].work].k];
            const int mb = B.end_edges[ends[j].end];
            if (pb.csg != pa.csg || (pb.a == pa.a && pb.b == pa.b)) continue;
            // Across an edge of a to the neighbouring patch of a's solid, of b
            // to b's, or both at a corner of the pair's domain.
            if (pb.a != pa.a &&
                (!(ma & 1) || !(mb & 1) || m.patches[pb.a].solid != m.patches[pa.a].solid))
                continue;
            if (pb.b != pa.b &&
                (!(ma & 2) || !(mb & 2) || m.patches[pb.b].solid != m.patches[pa.b].solid))
                continue;
            const auto& x = A.end_point[ends[i].end];
            const auto& y = B.end_point[ends[j].end];
            const double d = std::fmax(std::fmax(std::fabs(x[0] - y[0]), std::fabs(x[1] - y[1])),
                                       std::fabs(x[2] - y[2]));
            if (d < best_d) best_d = d, best = int(j);
        }
        if (best < 0) continue;
        Piece& B = works[ends[best].work].pieces[ends[best].piece];
        A.link[ends[i].end] = int(best);
        A.link_end[ends[i].end] = ends[best].end;
        B.link[ends[best].end] = int(i);
        B.link_end[ends[best].end] = ends[i].end;
    }
    // Links are stored as indices into `ends`; resolve them to (work, piece)
    // below via the same table.
    for (auto& w : works)
        for (auto& p : w.pieces)
            for (int e = 0; e < 2; ++e)
                if (p.link[e] >= 0) {
                    const End& o = ends[p.link[e]];
                    p.link[e] = o.work * 65536 + o.piece; // packed (work, piece)
                }
}

} // namespace

Result bake(const Module& module, const Options& options) {
    Result result;
    std::vector<int> objects;
    if (options.object >= 0)
        objects.push_back(options.object);
    else
        for (int o = 0; o < int(module.objects.size()); ++o) objects.push_back(o);
    const size_t total_pairs = module.pairs.size();
    size_t pairs_done = 0;
    for (int obj : objects) {
        std::vector<int> pairs;
        for (int k = 0; k < int(module.pairs.size()); ++k)
            if (module.pairs[k].object == obj && (options.pair < 0 || options.pair == k))
                pairs.push_back(k);
        if (pairs.empty()) continue;
        ObjectResult out;
        out.object = obj;
        out.name = obj < int(module.objects.size()) ? module.objects[obj] : std::to_string(obj);
        Stats& st = out.stats;
        st.pairs = pairs.size();
        // Stage 1: cell bounds of every patch in a pair, the object's frame.
        const auto t0 = Clock::now();
        // Stage 1 goes coarse to fine: the bounds of each patch's quarters
        // first, then the cells only of patches whose quarters' hull meets
        // that of a patch they are paired with (a pair whose coarse hulls
        // miss has no curve; on wheel2 a third of the patches have cells).
        // The object's frame is the hull of all the coarse bounds: it only
        // normalises scale, and every surface lies in it.
        RoundingGuard rounding;
        std::vector<Cells::Bound> coarse(module.patches.size());
        std::vector<Cells::Lines> lines(module.patches.size());
        std::vector<char> in(module.patches.size());
        std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
        for (int k : pairs)
            for (const int p : {module.pairs[k].a, module.pairs[k].b}) {
                if (in[p]) continue;
                in[p] = 1;
                lines[p] = Cells::lines(module, p);
                coarse[p] = Cells::coarse(module, p, lines[p]);
                for (int i = 0; i < 3; ++i)
                    if (finite(coarse[p][i])) {
                        lo[i] = std::fmin(lo[i], coarse[p][i].lo);
                        hi[i] = std::fmax(hi[i], coarse[p][i].hi);
                    }
            }
        std::vector<char> fine(module.patches.size());
        for (int k : pairs)
            if (overlap(coarse[module.pairs[k].a], coarse[module.pairs[k].b]))
                fine[module.pairs[k].a] = fine[module.pairs[k].b] = 1;
        Cells cells(module.patches.size());
        cells.reserve(size_t(std::count(fine.begin(), fine.end(), 1)));
        for (int k : pairs)
            for (const int p : {module.pairs[k].a, module.pairs[k].b})
                if (fine[p]) cells.add(module, p, lines[p]);
        double size = 0;
        for (int i = 0; i < 3; ++i) size = std::fmax(size, hi[i] - lo[i]);
        if (!(size > 0) || !std::isfinite(size)) size = 1.0;
        out.curves.scale = size;
        for (int i = 0; i < 3; ++i)
            out.curves.origin[i] = std::isfinite(lo[i]) ? 0.5 * lo[i] + 0.5 * hi[i] : 0.0;
        const double fscale = std::ldexp(1.0, -std::ilogb(size));
        // Seeds: 4D cell pairs whose 3D bounds overlap. A cell pair overlaps
        // only if each cell overlaps the other patch's hull, so the hulls go
        // first: most pairs end there, and the rest pair only the cells that
        // pass (the same seeds, in the same order, as all cell pairs give).
        std::vector<Cells::Bound> hulls(module.patches.size());
        for (size_t p = 0; p < module.patches.size(); ++p) {
            if (!cells.has(int(p))) continue;
            Cells::Bound h = cells.bound(int(p), 0);
            for (int c = 0; c < Cells::n * Cells::n; ++c)
                for (int i = 0; i < 3; ++i) h[i] = hull(h[i], cells.bound(int(p), c)[i]);
            hulls[p] = h;
        }
        // The seeds of pair k, appended to `seeds` when it is given; returns
        // whether there is one, and their hull. Only the hull is kept for
        // every pair: the seeds themselves are needed only by a second
        // attempt, and kept for every pair they were most of stage 1's time
        // (allocation and first touch of up to 64 x 64 boxes per pair).
        std::vector<int> ca, cb; // cells of the pair's patches a and b
        auto seeds_of = [&](int k, Box& seed_hull, std::vector<Box>* seeds) {
            const int pa = module.pairs[k].a, pb = module.pairs[k].b;
            if (!cells.has(pa) || !cells.has(pb)) return false;
            const auto& ha = hulls[pa];
            const auto& hb = hulls[pb];
            auto A = [&](int c) -> const Cells::Bound& { return cells.bound(pa, c); };
            auto B = [&](int c) -> const Cells::Bound& { return cells.bound(pb, c); };
            ca.clear();
            cb.clear();
            if (overlap(ha, hb)) {
                for (int c = 0; c < Cells::n * Cells::n; ++c)
                    if (overlap(A(c), hb)) ca.push_back(c);
                for (int c = 0; c < Cells::n * Cells::n; ++c)
                    if (overlap(ha, B(c))) cb.push_back(c);
                // A cell that misses the hull of the other side's remaining
                // cells overlaps none of them: dropping it changes no seed,
                // and the scans below are quadratic in what remains.
                auto hull_cells = [](const std::vector<int>& cs, auto&& bound) {
                    Cells::Bound h = bound(cs[0]);
                    for (const int c : cs)
                        for (int i = 0; i < 3; ++i) h[i] = hull(h[i], bound(c)[i]);
                    return h;
                };
                for (int round = 0; round < 2 && !ca.empty() && !cb.empty(); ++round) {
                    const Cells::Bound hcb = hull_cells(cb, B);
                    std::erase_if(ca, [&](int x) { return !overlap(A(x), hcb); });
                    if (ca.empty()) break;
                    const Cells::Bound hca = hull_cells(ca, A);
                    std::erase_if(cb, [&](int y) { return !overlap(hca, B(y)); });
                }
            }
            bool any = false;
            if (seeds) {
                for (const int x : ca)
                    for (const int y : cb)
                        if (overlap(A(x), B(y))) {
                            const Box b{cells.u(pa, x), cells.v(pa, x), cells.u(pb, y),
                                        cells.v(pb, y)};
                            seeds->push_back(b);
                            if (!any) seed_hull = b;
                            for (int i = 0; i < 4; ++i) seed_hull[i] = hull(seed_hull[i], b[i]);
                            any = true;
                        }
                return any;
            }
            // The hull only: that of the seeds (x, y) is the hull of the
            // cells x that overlap some y times that of the cells y that
            // overlap some x, so each cell's scan stops at its first partner.
            auto hull_of = [&](const std::vector<int>& cs, int pc, const std::vector<int>& others,
                               int po, Interval& u, Interval& v) {
                bool found = false;
                for (const int c : cs)
                    for (const int o : others)
                        if (overlap(cells.bound(pc, c), cells.bound(po, o))) {
                            u = found ? hull(u, cells.u(pc, c)) : cells.u(pc, c);
                            v = found ? hull(v, cells.v(pc, c)) : cells.v(pc, c);
                            found = true;
                            break;
                        }
                return found;
            };
            return hull_of(ca, pa, cb, pb, seed_hull[0], seed_hull[1]) &&
                   hull_of(cb, pb, ca, pa, seed_hull[2], seed_hull[3]);
        };
        std::vector<std::pair<int, Box>> seeded;
        for (int k : pairs) {
            Box seed_hull;
            if (seeds_of(k, seed_hull, nullptr))
                seeded.push_back({k, seed_hull});
            else
                ++st.pairs_culled;
        }
        st.t_cull_s = seconds_since(t0);
        // Stages 2-3 per pair.
        const auto t1 = Clock::now();
        std::vector<PairWork> works;
        std::vector<std::unique_ptr<PairBaker>> bakers;
        for (const auto& [k, seed_hull] : seeded) {
            const auto t_pair = Clock::now();
            const uint64_t visited_before = st.boxes_visited;
            std::vector<Box> seeds;
            auto pb = std::make_unique<PairBaker>(module, options, k, fscale, st, out.unresolved);
            PairWork w;
            bool ok = false;
            for (int attempt = 0; attempt < 6; ++attempt) {
                // The hull and the cells both with salt 0: a pair that
                // bakes from the cells bakes as it did before the hull came.
                pb->start_attempt(uint64_t(attempt == 0 ? 0 : attempt - 1));
                w = PairWork{};
                w.k = k;
                // The first attempt starts from the hull of the pair's seed
                // cells: the cell grid's lines are fixed planes, and started
                // from the cells themselves a curve running along one of
                // them (a groove's edge along the tire) failed every face
                // search there. The hull also holds what lies between the
                // cells (the collapsed centre of a cap coplanar with another
                // one, whose cells do not overlap): whatever ends the first
                // attempt, the second starts from the cells; later ones from
                // the whole domain, with other split points.
                const std::vector<Box> whole{pb->domain()};
                if (attempt == 1) {
                    Box h;
                    seeds_of(k, h, &seeds);
                }
                const std::vector<Box> start = attempt == 0   ? std::vector<Box>{seed_hull}
                                               : attempt == 1 ? seeds
                                                              : whole;
                const auto t_att = Clock::now();
                const uint64_t v_att = st.boxes_visited;
                ok = pb->curves(start, w) && link_pair(*pb, w);
                if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '6')
                    std::fprintf(stderr, "bake: pair %d attempt %d ok %d %.3f s %llu boxes\n", k,
                                 attempt, int(ok), seconds_since(t_att),
                                 (unsigned long long)(st.boxes_visited - v_att));
                if (ok || (attempt > 0 && !pb->retryable())) break;
            }
            if (!ok) pb->flush();
            const size_t pieces = ok ? w.pieces.size() : 0; // for the trace below
            if (ok && !w.pieces.empty()) {
                // End points of open pieces, for linking across patches.
                for (Piece& pc : w.pieces) {
                    if (pc.closed) continue;
                    for (int e = 0; e < 2; ++e) {
                        const Arc& arc = e == 0 ? pc.arcs.front() : pc.arcs.back();
                        const Crossing& c = w.boxes[arc.box].crossings[e == 0 ? arc.c0 : arc.c1];
                        const int em = edge_mask(*pb, w.boxes[arc.box].box, c);
                        if (em == 0) continue;
                        pc.end_edges[e] = em;
                        double P[3];
                        point_eval(module, module.pairs[k].a, c.point[0], c.point[1], P);
                        for (int i = 0; i < 3; ++i) pc.end_point[e][i] = P[i] * fscale;
                    }
                }
                works.push_back(std::move(w));
                bakers.push_back(std::move(pb));
            }
            if (debugging() &&
                (seconds_since(t_pair) > 0.2 || std::getenv("SHAPES_BAKE_DEBUG")[0] == '6'))
                std::fprintf(stderr, "bake: pair %d curves took %.3f s, %llu boxes, %zu pieces\n",
                             k, seconds_since(t_pair),
                             (unsigned long long)(st.boxes_visited - visited_before), pieces);
            ++pairs_done;
            if (options.progress) options.progress(pairs_done, total_pairs);
        }
        link_pieces(module, works, 1e-7);
        st.t_param_s = seconds_since(t1);
        // Orientation: walk each chain of linked pieces from its first piece
        // so that every link runs from a piece's end to the next one's start.
        const auto unpack = [&](int packed) -> Piece& {
            return works[packed / 65536].pieces[packed % 65536];
        };
        std::map<const Piece*, uint32_t> curve_index;
        std::vector<Piece*> order;
        {
            std::map<const Piece*, bool> seen;
            for (auto& w : works)
                for (auto& p : w.pieces) {
                    if (seen[&p]) continue;
                    // Backwards (out through end 0) to the chain's first piece;
                    // a cycle brings us back to p.
                    Piece* cur = &p;
                    int from = 0;
                    for (size_t steps = 0; cur->link[from] >= 0; ++steps) {
                        Piece& nx = unpack(cur->link[from]);
                        const int e = cur->link_end[from];
                        if (&nx == &p || steps > order.size() + 65536) {
                            cur = &p;
                            from = 0;
                            break;
                        }
                        cur = &nx;
                        from = 1 - e;
                    }
                    int first_end = from; // the start of the chain
                    while (cur && !seen[cur]) {
                        seen[cur] = true;
                        cur->reversed = first_end == 1;
                        order.push_back(cur);
                        const int out_end = 1 - first_end;
                        if (cur->link[out_end] < 0) break;
                        first_end = cur->link_end[out_end];
                        cur = &unpack(cur->link[out_end]);
                    }
                }
        }
        for (size_t i = 0; i < order.size(); ++i) curve_index[order[i]] = uint32_t(i);
        // Stages 4-5.
        const auto t2 = Clock::now();
        curve::CurveSet& cs = out.curves;
        std::map<int, size_t> work_of;
        for (size_t w = 0; w < works.size(); ++w) work_of[works[w].k] = w;
        std::vector<bool> pair_failed(module.pairs.size(), false);
        std::vector<bool> stage_started(module.pairs.size(), false);
        struct Built {
            std::vector<curve::ParamRegion> regions;
            std::vector<curve::ConvergenceRegion> conv;
        };
        std::vector<Built> built(order.size());
        for (size_t i = 0; i < order.size(); ++i) {
            Piece& pc = *order[i];
            PairWork& w = works[work_of[pc.pair]];
            if (pair_failed[pc.pair]) continue;
            if (pc.reversed) {
                std::reverse(pc.arcs.begin(), pc.arcs.end());
                for (Arc& a : pc.arcs) std::swap(a.c0, a.c1);
            }
            PairBaker& pb = *bakers[work_of[pc.pair]];
            if (!stage_started[pc.pair]) {
                pb.start_stage();
                stage_started[pc.pair] = true;
            }
            RegionBaker rb(pb, options, w.boxes);
            for (const Run& run : runs_of(pb, pc, w.boxes)) {
                const auto t_run = Clock::now();
                curve::ParamRegion pr;
                pr.var = uint8_t(run.var);
                pr.lo = run.lo;
                pr.hi = run.hi;
                std::vector<curve::ConvergenceRegion> conv;
                if (!rb.convergence_regions(run, conv)) {
                    // Where no region was proven: the run's boxes whose arcs
                    // reach that value, or the nearest one. Their geometry
                    // names a pole or a tangency there, as for stage 2.
                    const double at = rb.failed_at();
                    std::vector<Box> near;
                    size_t nearest = 0;
                    double best = INFINITY;
                    for (size_t q = 0; q < run.boxes.size(); ++q) {
                        const auto [lo, hi] = run.range[q];
                        const double d = at < lo ? lo - at : at > hi ? at - hi : 0.0;
                        if (d == 0.0) near.push_back(w.boxes[run.boxes[q]].box);
                        if (d < best) best = d, nearest = q;
                    }
                    if (near.empty()) near.push_back(w.boxes[run.boxes[nearest]].box);
                    Box b = near[0];
                    for (const Box& x : near)
                        for (int j = 0; j < 4; ++j) b[j] = hull(b[j], x[j]);
                    pb.diagnose_unresolved(
                        b, near, pb.timed_out() ? "time limit" : "convergence not proven",
                        "Newton convergence could not be proven for this part of the curve "
                        "within the limits (shapesc bake --max-conv-depth, --max-proof-depth, "
                        "--time-limit); the surfaces are close to tangent or badly scaled here",
                        1e-2);
                    pair_failed[pc.pair] = true;
                    break;
                }
                if (debugging() && std::getenv("SHAPES_BAKE_DEBUG")[0] == '6')
                    std::fprintf(stderr,
                                 "bake: pair %d run u%d [%.6g, %.6g] (%zu boxes): %zu "
                                 "convergence regions in %.3f s (%llu proofs, %llu steps so "
                                 "far in the pair)\n",
                                 pc.pair, run.var, run.lo, run.hi, run.boxes.size(), conv.size(),
                                 seconds_since(t_run), (unsigned long long)rb.proofs(),
                                 (unsigned long long)rb.steps());
                std::sort(conv.begin(), conv.end(),
                          [](const auto& x, const auto& y) { return x.lo < y.lo; });
                pr.first_conv = uint32_t(built[i].conv.size());
                pr.conv_count = uint32_t(conv.size());
                built[i].regions.push_back(pr);
                built[i].conv.insert(built[i].conv.end(), conv.begin(), conv.end());
            }
        }
        // Assemble the CurveSet, leaving out failed pairs (and unlinking
        // their pieces).
        std::vector<uint32_t> final_index(order.size(), curve::no_curve);
        for (size_t i = 0; i < order.size(); ++i) {
            if (pair_failed[order[i]->pair] || built[i].regions.empty()) continue;
            final_index[i] = uint32_t(cs.curves.size());
            curve::Curve c;
            c.pair = uint32_t(order[i]->pair);
            c.closed = order[i]->closed;
            c.first_region = uint32_t(cs.regions.size());
            c.region_count = uint32_t(built[i].regions.size());
            const uint32_t base = uint32_t(cs.conv.size());
            for (curve::ParamRegion pr : built[i].regions) {
                pr.first_conv += base;
                cs.regions.push_back(pr);
            }
            cs.conv.insert(cs.conv.end(), built[i].conv.begin(), built[i].conv.end());
            cs.curves.push_back(c);
        }
        for (size_t i = 0; i < order.size(); ++i) {
            if (final_index[i] == curve::no_curve) continue;
            curve::Curve& c = cs.curves[final_index[i]];
            const Piece& pc = *order[i];
            const int out_end = pc.reversed ? 0 : 1;
            if (pc.link[out_end] >= 0) {
                const size_t j = curve_index[&unpack(pc.link[out_end])];
                if (final_index[j] != curve::no_curve) {
                    c.next = final_index[j];
                    cs.curves[final_index[j]].prev = final_index[i];
                }
            }
        }
        for (auto& pb : bakers) pb->flush();
        st.t_conv_s = seconds_since(t2);
        for (size_t k = 0; k < module.pairs.size(); ++k)
            if (module.pairs[k].object == obj && !pair_failed[k] && work_of.count(int(k)))
                ++st.pairs_with_curves;
        // Newton from the stored start points, as the run time does it.
        ModuleKernel kernel{&module};
        uint64_t iters = 0;
        for (uint32_t ci = 0; ci < cs.curves.size(); ++ci) {
            const curve::Curve& c = cs.curves[ci];
            for (uint32_t r = c.first_region; r < c.first_region + c.region_count; ++r) {
                const curve::ParamRegion& pr = cs.regions[r];
                for (uint32_t q = pr.first_conv; q < pr.first_conv + pr.conv_count; ++q) {
                    const auto& cr = cs.conv[q];
                    for (int t = 0; t <= 4; ++t) {
                        const double v =
                            t == 4 ? cr.hi : std::fmin(cr.lo + (cr.hi - cr.lo) * (t / 4.0), cr.hi);
                        const curve::CurvePoint p = curve::evaluate(cs, ci, r, v, kernel);
                        ++st.newton_samples;
                        if (p.status == curve::Status::Converged)
                            iters += p.iterations;
                        else
                            ++st.newton_failures; // OutOfRange cannot happen: v is in [lo, hi]
                    }
                }
            }
        }
        const uint64_t ok = st.newton_samples - st.newton_failures;
        st.newton_iterations_mean = ok ? double(iters) / double(ok) : 0.0;
        result.objects.push_back(std::move(out));
    }
    return result;
}

VerifyReport verify(const Module& module, const curve::CurveSet& cs, uint64_t samples,
                    uint64_t seed, double residual_tol, double agree_tol) {
    VerifyReport rep;
    if (cs.conv.empty() || samples == 0) return rep;
    // (curve, region, conv) of every convergence region.
    struct Where {
        uint32_t curve, region, conv;
    };
    std::vector<Where> all;
    for (uint32_t ci = 0; ci < cs.curves.size(); ++ci) {
        const curve::Curve& c = cs.curves[ci];
        for (uint32_t r = c.first_region; r < c.first_region + c.region_count; ++r)
            for (uint32_t q = cs.regions[r].first_conv;
                 q < cs.regions[r].first_conv + cs.regions[r].conv_count; ++q)
                all.push_back({ci, r, q});
    }
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<size_t> pick(0, all.size() - 1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    ModuleKernel kernel{&module};
    const double fscale = std::ldexp(1.0, -std::ilogb(cs.scale > 0 ? cs.scale : 1.0));
    uint64_t iters = 0;
    auto fail = [&](const std::string& why) {
        if (rep.failures.size() < 8) rep.failures.push_back(why);
    };
    for (uint64_t n = 0; n < samples; ++n) {
        const Where w = all[pick(rng)];
        const curve::ConvergenceRegion& cr = cs.conv[w.conv];
        const curve::ParamRegion& pr = cs.regions[w.region];
        const double t = unit(rng);
        const double c = n % 64 == 0 ? cr.lo : n % 64 == 1 ? cr.hi : cr.lo + (cr.hi - cr.lo) * t;
        const double cc = std::clamp(c, cr.lo, cr.hi);
        ++rep.samples;
        const curve::CurvePoint p = curve::evaluate(cs, w.curve, w.region, cc, kernel);
        char buf[256];
        if (p.status != curve::Status::Converged) {
            std::snprintf(buf, sizeof buf, "curve %u region %u: u%d = %.17g did not converge",
                          w.curve, w.region, int(pr.var), cc);
            fail(buf);
            continue;
        }
        ++rep.converged;
        iters += p.iterations;
        const double rel = p.residual / cs.scale;
        rep.max_residual = std::fmax(rep.max_residual, rel);
        if (!(rel <= residual_tol)) {
            std::snprintf(buf, sizeof buf,
                          "curve %u region %u: u%d = %.17g residual %.3g of the size", w.curve,
                          w.region, int(pr.var), cc, rel);
            fail(buf);
            continue;
        }
        // Krawczyk about the returned point, u_var fixed at c.
        const int var = pr.var;
        const int k = int(cs.curves[w.curve].pair);
        bool ok = false;
        {
            RoundingGuard rounding;
            Vec3 X, m, d;
            for (int i = 0, j = 0; i < 4; ++i)
                if (i != var) {
                    const double v = p.u[i];
                    const double e = agree_tol * std::fmax(1.0, std::fabs(v));
                    X[j] = Interval(-(e - v), v + e);
                    m[j] = Interval(v);
                    d[j] = X[j] - m[j];
                    ++j;
                }
            auto box = [&](const Vec3& dep) {
                std::array<Interval, 4> b;
                b[var] = Interval(cc);
                for (int i = 0, j = 0; i < 4; ++i)
                    if (i != var) b[i] = dep[j++];
                return b;
            };
            Interval Fv[3], J[3][4], Fm[3];
            module.kernels.pair_FJ_iv(k, box(X).data(), Fv, J);
            module.kernels.pair_F_iv(k, box(m).data(), Fm);
            for (int i = 0; i < 3; ++i) {
                Fm[i] = Interval(-((-Fm[i].lo) * fscale), Fm[i].hi * fscale);
                for (int j = 0; j < 4; ++j)
                    J[i][j] = Interval(-((-J[i][j].lo) * fscale), J[i][j].hi * fscale);
            }
            const Regularity R = regularity_scaled(drop_column(J, var));
            if (R.regular) {
                const Vec3 CF = mul(R.C, Vec3{Fm[0], Fm[1], Fm[2]});
                const Vec3 Ed = mul(R.E, d);
                ok = true;
                for (int j = 0; j < 3; ++j) {
                    const Interval K = m[j] - CF[j] + Ed[j];
                    ok = ok && K.lo > X[j].lo && K.hi < X[j].hi;
                }
            }
        }
        if (!ok) {
            std::snprintf(buf, sizeof buf,
                          "curve %u region %u: u%d = %.17g: no root certified within %.0e of the "
                          "Newton result",
                          w.curve, w.region, var, cc, agree_tol);
            fail(buf);
            continue;
        }
        ++rep.certified;
    }
    rep.mean_iterations = rep.converged ? double(iters) / double(rep.converged) : 0.0;
    return rep;
}

} // namespace shapes::bake
