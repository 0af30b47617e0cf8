// See csg_draw.hpp.
#include "csg_draw.hpp"

#include "bake_command.hpp"
#include "ir/plan.hpp"
#include "shapes/curve_eval.hpp"
#include "shapes/shobj.hpp"
#include "shapes/tess.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <unistd.h>

namespace shapes::driver {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A patch's position and first derivatives at (u, v), from the scene's IR
// evaluated in double: the nodes it depends on, operands first.
class IrPatch {
  public:
    IrPatch(const ir::Graph& g, const ir::PatchPlan& pp) : g_(g) {
        for (int k = 0; k < 3; ++k) roots_[k] = pp.position[size_t(k)];
        for (int k = 0; k < 3; ++k) roots_[3 + k] = pp.du[size_t(k)];
        for (int k = 0; k < 3; ++k) roots_[6 + k] = pp.dv[size_t(k)];
        std::vector<char> seen(g.size(), 0);
        std::vector<ir::NodeId> stack(roots_.begin(), roots_.end());
        while (!stack.empty()) {
            const ir::NodeId id = stack.back();
            stack.pop_back();
            if (id == ir::kNoNode || seen[size_t(id)]) continue;
            seen[size_t(id)] = 1;
            order_.push_back(id);
            const ir::Node& n = g.node(id);
            if (n.op == ir::Op::Const || n.op == ir::Op::Var) continue;
            stack.push_back(n.a);
            if (n.b != ir::kNoNode) stack.push_back(n.b);
        }
        std::sort(order_.begin(), order_.end());
    }
    // out: P, Pu, Pv (9 values).
    void at(double u, double v, std::vector<double>& value, double out[9]) const {
        if (value.size() < g_.size()) value.assign(g_.size(), 0.0);
        for (const ir::NodeId id : order_) {
            const ir::Node& n = g_.node(id);
            double& o = value[size_t(id)];
            if (n.op == ir::Op::Const)
                o = n.value;
            else if (n.op == ir::Op::Var)
                o = n.k == 0 ? u : n.k == 1 ? v : 0.0;
            else
                o = ir::eval_op(n.op, value[size_t(n.a)],
                                n.b == ir::kNoNode ? 0.0 : value[size_t(n.b)], n.k);
        }
        for (int k = 0; k < 9; ++k)
            out[k] = roots_[k] == ir::kNoNode ? 0.0 : value[size_t(roots_[k])];
    }

  private:
    const ir::Graph& g_;
    std::array<ir::NodeId, 9> roots_{};
    std::vector<ir::NodeId> order_;
};

// The run time's pair kernel over the IR: F = f_a(u0, u1) - f_b(u2, u3).
struct IrKernel {
    const std::vector<IrPatch>* patches;
    const std::vector<ir::CsgPair>* pairs;
    mutable std::vector<double> scratch;
    void fj(uint32_t pair, const double* u, double* F, double (*J)[4]) const {
        const ir::CsgPair& p = (*pairs)[pair];
        double A[9], B[9];
        (*patches)[size_t(p.a)].at(u[0], u[1], scratch, A);
        (*patches)[size_t(p.b)].at(u[2], u[3], scratch, B);
        for (int i = 0; i < 3; ++i) {
            F[i] = A[i] - B[i];
            J[i][0] = A[3 + i];
            J[i][1] = A[6 + i];
            J[i][2] = -B[3 + i];
            J[i][3] = -B[6 + i];
        }
    }
    void point(uint32_t pair, const double* u, double* P) const {
        double A[9];
        (*patches)[size_t((*pairs)[pair].a)].at(u[0], u[1], scratch, A);
        for (int i = 0; i < 3; ++i) P[i] = A[i];
    }
};

// A temporary folder, removed at the end.
class TempDir {
  public:
    bool make(std::string& error) {
        std::error_code ec;
        std::string tmpl = (fs::temp_directory_path(ec) / "shapes-render-XXXXXX").string();
        if (ec || !mkdtemp(tmpl.data())) {
            error = "cannot create a temporary folder for the bake";
            return false;
        }
        path_ = tmpl;
        return true;
    }
    ~TempDir() {
        if (!path_.empty()) {
            std::error_code ec;
            fs::remove_all(path_, ec);
        }
    }
    const fs::path& path() const { return path_; }

  private:
    fs::path path_;
};

} // namespace

bool csg_instances(const CsgDrawRequest& rq, player::DrawScene& ds, CsgDrawSummary& summary,
                   std::string& error) {
    // The baked object: baked once per process and object (the window asks
    // again at every change of density), in a folder removed at exit.
    static TempDir cache;
    static std::map<std::string, std::string> baked;
    std::string path = rq.shobj;
    if (path.empty()) {
        const std::string key = rq.model.input + "\n" + rq.object;
        if (const auto it = baked.find(key); it != baked.end()) path = it->second;
    }
    if (path.empty()) {
        if (cache.path().empty() && !cache.make(error)) return false;
        BakeRequest br;
        br.model = rq.model;
        br.output = (cache.path() / ("object" + std::to_string(baked.size()) + ".shobj")).string();
        br.object = rq.object;
        br.quiet = true;
        std::fflush(stdout);
        const int status = bake(br);
        if (status != 0) {
            error = "object '" + rq.object +
                    "' could not be baked and trimmed (the bake's messages above say why)";
            return false;
        }
        path = br.output;
        baked[rq.model.input + "\n" + rq.object] = path;
    }
    const shobj::Result<shobj::Loaded> loaded = shobj::read_file(path);
    if (!loaded) {
        error = loaded.error().to_string();
        return false;
    }
    const shobj::Object& obj = loaded->object;
    // The object must be the one this model's code was baked for.
    Request cpp = rq.model;
    cpp.target = Target::Cpp;
    const Result code = compile(cpp);
    if (!code.ok) {
        error = code.diagnostics;
        return false;
    }
    shobj::Identity id;
    id.code_hash = shobj::code_hash(code.text);
    id.pair_count = uint32_t(code.pairs);
    id.module = obj.identity.module;
    if (const auto why = shobj::check_identity(obj, id)) {
        error = path + ": " + *why + " (bake the model again)";
        return false;
    }
    if (!obj.object_name.empty() && obj.object_name != rq.object) {
        error = path + ": holds object '" + obj.object_name + "', not '" + rq.object + "'";
        return false;
    }
    if (obj.trim.empty()) {
        error = path + ": the object has no trimmed domains (it was baked with unresolved "
                       "pairs, or by an older shapesc): bake it again and read the bake's "
                       "messages";
        return false;
    }
    // The IR kernels.
    ir::Scene scene;
    std::string diagnostics;
    if (!load_scene(rq.model, scene, diagnostics)) {
        error = diagnostics;
        return false;
    }
    const ir::Plan plan = ir::make_plan(scene);
    std::vector<IrPatch> patches;
    patches.reserve(plan.patches.size());
    for (const ir::PatchPlan& pp : plan.patches) patches.emplace_back(scene.graph, pp);
    IrKernel kernel{&patches, &plan.pairs, {}};
    const trim::TrimSet& ts = obj.trim;
    const curve::CurveSet& cs = obj.curves;
    std::vector<uint32_t> curve_of(cs.regions.size(), 0);
    for (uint32_t c = 0; c < cs.curves.size(); ++c)
        for (uint32_t r = 0; r < cs.curves[c].region_count; ++r)
            curve_of[cs.curves[c].first_region + r] = c;

    // Curve points: once per span, shared by both patches of its curve.
    const auto t0 = Clock::now();
    const double curve_edge = rq.edge / rq.n;
    std::vector<tess::SpanPoints> points(ts.spans.size());
    for (size_t s = 0; s < ts.spans.size(); ++s) {
        const trim::Span& sp = ts.spans[s];
        // The span's ends in its own region (the stored curve vertices may
        // come from another region's evaluation) give its segment count.
        const curve::CurvePoint e0 =
            curve::evaluate(cs, curve_of[sp.region], sp.region, sp.t0, kernel);
        const curve::CurvePoint e1 =
            curve::evaluate(cs, curve_of[sp.region], sp.region, sp.t1, kernel);
        if (e0.status != curve::Status::Converged || e1.status != curve::Status::Converged) {
            ++summary.newton_failures;
            error = "a span end of region " + std::to_string(sp.region) +
                    " did not converge from its certified start (a bake bug: report it with "
                    "the model)";
            return false;
        }
        summary.curve_points += 2;
        // m from the chords, raised where a segment of the arc came out
        // longer than the edge (uneven speed in t, a curve that bends): the
        // cutter needs every curve edge shorter than 2 edge, since it never
        // cuts one. Both patches use these points, so both see the same m.
        int m = tess::span_segments(e0.u, e1.u, curve_edge);
        tess::SpanPoints& out = points[s];
        for (int attempt = 0;; ++attempt) {
            out.u.assign(size_t(m) + 1, {});
            out.p.assign(size_t(m) + 1, {});
            out.u[0] = e0.u, out.p[0] = ts.curve_vertices[sp.v0].p;
            out.u[size_t(m)] = e1.u, out.p[size_t(m)] = ts.curve_vertices[sp.v1].p;
            for (int j = 1; j < m; ++j) {
                const curve::CurvePoint cp = curve::evaluate(
                    cs, curve_of[sp.region], sp.region, tess::span_parameter(sp, j, m), kernel);
                if (cp.status != curve::Status::Converged) {
                    ++summary.newton_failures;
                    char buf[160];
                    std::snprintf(buf, sizeof buf,
                                  "the curve point at parameter %.17g of region %u did not "
                                  "converge from its certified start (a bake bug: report it with "
                                  "the model)",
                                  tess::span_parameter(sp, j, m), sp.region);
                    error = buf;
                    return false;
                }
                out.u[size_t(j)] = cp.u, out.p[size_t(j)] = cp.p;
                ++summary.curve_points;
            }
            // The longest segment, in either patch domain.
            double longest = 0;
            for (int j = 0; j < m; ++j) {
                const auto& a = out.u[size_t(j)];
                const auto& b = out.u[size_t(j) + 1];
                longest = std::max({longest, std::hypot(b[0] - a[0], b[1] - a[1]),
                                    std::hypot(b[2] - a[2], b[3] - a[3])});
            }
            if (!(longest > rq.edge) || attempt >= 3 || m >= 4096) break;
            m = std::min(4096, int(std::ceil(m * longest / curve_edge)));
        }
    }
    summary.curve_seconds = seconds_since(t0);
    summary.spans = ts.spans.size();

    // The patches.
    const auto t1 = Clock::now();
    tess::TrimmedInstances out;
    for (const trim::PatchTrim& pt : ts.patches) {
        ++summary.patches;
        if (pt.patch >= scene.patches.size()) {
            error = path + ": patch " + std::to_string(pt.patch) + " is not in the model";
            return false;
        }
        const ir::Patch& patch = scene.patches[pt.patch];
        switch (pt.state) {
        case trim::State::dropped:
            ++summary.dropped;
            break;
        case trim::State::whole: {
            ++summary.whole;
            summary.drawn.push_back(int(pt.patch));
            tess::PatchDomain d;
            d.lo[0] = patch.u.lo, d.hi[0] = patch.u.hi, d.lo[1] = patch.v.lo, d.hi[1] = patch.v.hi;
            const tess::StaticMesh m = tess::untrimmed(int(pt.patch), d);
            summary.static_triangles += m.triangles.size();
            if (!tess::subdivide_whole(m, rq.edge, pt.flip, out)) {
                error = "patch " + patch.name + " could not be cut at edge length " +
                        std::to_string(rq.edge) + " (too many sampling triangles: raise --edge)";
                return false;
            }
            break;
        }
        case trim::State::trimmed:
            ++summary.trimmed;
            summary.drawn.push_back(int(pt.patch));
            summary.static_triangles += pt.triangle_count;
            if (!tess::subdivide_trimmed(ts, pt, points, rq.edge, out)) {
                error = "patch " + patch.name + " could not be cut at edge length " +
                        std::to_string(rq.edge) + " (too many sampling triangles: raise --edge)";
                return false;
            }
            break;
        }
    }
    summary.subdivide_seconds = seconds_since(t1);
    ds.trimmed_nnn.insert(ds.trimmed_nnn.end(), out.nnn.begin(), out.nnn.end());
    ds.trimmed_nn1.insert(ds.trimmed_nn1.end(), out.nn1.begin(), out.nn1.end());
    return true;
}

} // namespace shapes::driver
