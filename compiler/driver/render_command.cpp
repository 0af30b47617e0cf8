// `shapesc render`. See render_command.hpp.
#include "render_command.hpp"

#include "csg_draw.hpp"

#include "shapes/player.hpp"
#include "shapes/tess.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

namespace shapes::driver {

namespace {

// The position of one patch at (u, v), from the nodes it depends on only
// (the scene's graph is shared by all patches).
class PatchPoints {
  public:
    // `values`: scratch for every node of the graph, shared by all patches
    // (each point recomputes the nodes of its own patch).
    PatchPoints(const ir::Graph& g, const ir::Patch& p, std::vector<double>& values)
        : g_(g), p_(p), value_(values) {
        std::vector<char> seen(g.size(), 0);
        std::vector<ir::NodeId> stack(p.position.begin(), p.position.end());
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
        std::sort(order_.begin(), order_.end()); // operands first
        if (value_.size() < g.size()) value_.assign(g.size(), 0.0);
    }
    std::array<double, 3> at(double u, double v) {
        for (const ir::NodeId id : order_) {
            const ir::Node& n = g_.node(id);
            double& out = value_[size_t(id)];
            if (n.op == ir::Op::Const)
                out = n.value;
            else if (n.op == ir::Op::Var)
                out = n.k == 0 ? u : n.k == 1 ? v : 0.0;
            else
                out = ir::eval_op(n.op, value_[size_t(n.a)],
                                  n.b == ir::kNoNode ? 0.0 : value_[size_t(n.b)], n.k);
        }
        return {value_[size_t(p_.position[0])], value_[size_t(p_.position[1])],
                value_[size_t(p_.position[2])]};
    }

  private:
    const ir::Graph& g_;
    const ir::Patch& p_;
    std::vector<ir::NodeId> order_;
    std::vector<double>& value_;
};

// The geometric error of the drawn triangles: on sampled sampling triangles
// (at most `budget`, evenly spread), for every triangle of the instance
// mesh, the distance between the surface and the flat triangle at its three
// edge midpoints and its centroid (the surface point at the domain point
// against the mean of the corners' surface points), in double.
void estimate_error(const ir::Scene& scene, const std::vector<tess::SamplingTriangle>& instances,
                    int n, size_t budget, DrawSummary& out) {
    if (instances.empty()) return;
    std::vector<double> values;
    std::map<int, PatchPoints> points;
    const size_t stride = std::max<size_t>(1, instances.size() / budget);
    double sum = 0;
    uint64_t count = 0;
    using P3 = std::array<double, 3>;
    auto dist = [](const P3& a, const P3& b) {
        return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                         (a[2] - b[2]) * (a[2] - b[2]));
    };
    for (size_t t = 0; t < instances.size(); t += stride) {
        const tess::SamplingTriangle& st = instances[t];
        auto it = points.find(st.patch);
        if (it == points.end())
            it = points
                     .emplace(st.patch,
                              PatchPoints(scene.graph, scene.patches[size_t(st.patch)], values))
                     .first;
        PatchPoints& pp = it->second;
        // The surface at grid point (i, j) / n of the sampling triangle
        // (barycentric weights 1 - (i + j) / n, i / n, j / n).
        auto at = [&](double i, double j) {
            const double w1 = i / n, w2 = j / n, w0 = 1 - w1 - w2;
            return pp.at(w0 * st.p[0][0] + w1 * st.p[1][0] + w2 * st.p[2][0],
                         w0 * st.p[0][1] + w1 * st.p[1][1] + w2 * st.p[2][1]);
        };
        for (int j = 0; j < n; ++j)
            for (int i = 0; i + j < n; ++i)
                for (int up = 0; up < (i + j + 1 < n ? 2 : 1); ++up) {
                    const double c[3][2] = {{double(up ? i + 1 : i), double(j)},
                                            {double(i + 1), double(up ? j + 1 : j)},
                                            {double(i), double(j + 1)}};
                    P3 P[3];
                    for (int v = 0; v < 3; ++v) P[v] = at(c[v][0], c[v][1]);
                    double worst = 0;
                    for (int e = 0; e < 3; ++e) {
                        const int a = e, b = (e + 1) % 3;
                        const P3 S = at(0.5 * (c[a][0] + c[b][0]), 0.5 * (c[a][1] + c[b][1]));
                        const P3 M{0.5 * (P[a][0] + P[b][0]), 0.5 * (P[a][1] + P[b][1]),
                                   0.5 * (P[a][2] + P[b][2])};
                        worst = std::max(worst, dist(S, M));
                    }
                    const P3 S = at((c[0][0] + c[1][0] + c[2][0]) / 3.0,
                                    (c[0][1] + c[1][1] + c[2][1]) / 3.0);
                    const P3 M{(P[0][0] + P[1][0] + P[2][0]) / 3.0,
                               (P[0][1] + P[1][1] + P[2][1]) / 3.0,
                               (P[0][2] + P[1][2] + P[2][2]) / 3.0};
                    worst = std::max(worst, dist(S, M));
                    if (std::isfinite(worst)) {
                        out.max_error = std::max(out.max_error, worst);
                        sum += worst;
                        ++count;
                    }
                }
        ++out.error_samples;
    }
    out.mean_error = count ? sum / double(count) : 0.0;
}

// The solids under a CSG node, and whether any operation is there.
void collect(const ir::Scene& s, int node, std::vector<int>& solids, bool& csg) {
    const ir::CsgNode& c = s.csg[size_t(node)];
    if (c.op == ir::CsgOp::Leaf) {
        solids.push_back(c.solid);
        return;
    }
    csg = true;
    collect(s, c.left, solids, csg);
    collect(s, c.right, solids, csg);
}

std::string where(const ir::SourceLoc& l) {
    return l.file + ":" + std::to_string(l.line) + ":" + std::to_string(l.col);
}

bool parse_view(const std::string& text, player::View& v, std::string& error) {
    if (text.empty()) return true;
    std::vector<double> parts;
    std::stringstream ss(text);
    for (std::string item; std::getline(ss, item, ',');) {
        char* end = nullptr;
        const double x = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !std::isfinite(x)) {
            error = "--view expects AZIMUTH,ELEVATION[,DISTANCE] (degrees, degrees, model units), "
                    "got '" +
                    text + "'";
            return false;
        }
        parts.push_back(x);
    }
    if (parts.size() < 2 || parts.size() > 3 || (parts.size() == 3 && !(parts[2] > 0))) {
        error = "--view expects AZIMUTH,ELEVATION[,DISTANCE] with DISTANCE > 0, got '" + text + "'";
        return false;
    }
    v.azimuth_deg = parts[0];
    v.elevation_deg = std::clamp(parts[1], -89.9, 89.9);
    if (parts.size() == 3) v.distance = parts[2];
    return true;
}

} // namespace

int prepare_draw(const RenderRequest& rq, player::DrawScene& ds, DrawSummary& summary) {
    if (std::filesystem::path(rq.model.input).extension() == ".shobj") {
        std::fprintf(stderr,
                     "shapesc: render: '%s' is a runtime object, which holds no shader code; "
                     "render its model, the .shape file, instead\n",
                     rq.model.input.c_str());
        return 2;
    }
    if (!(rq.edge > 0) || !std::isfinite(rq.edge)) {
        std::fprintf(stderr, "shapesc: render: --edge must be a positive length\n");
        return 2;
    }
    if (rq.n < 1 || rq.n > 64) {
        std::fprintf(stderr, "shapesc: render: --n must be 1..64\n");
        return 2;
    }
    std::string error;
    if (!parse_view(rq.view, summary.view, error)) {
        std::fprintf(stderr, "shapesc: render: %s\n", error.c_str());
        return 2;
    }
    ir::Scene scene;
    std::string diagnostics;
    if (!load_scene(rq.model, scene, diagnostics)) {
        std::fputs(diagnostics.c_str(), stderr);
        return 1;
    }
    // --shobj holds one object: with several CSG objects, name it.
    if (!rq.shobj.empty() && rq.object.empty()) {
        size_t csg_objects = 0;
        for (const ir::Object& o : scene.objects) {
            std::vector<int> solids;
            bool csg = false;
            collect(scene, o.root, solids, csg);
            csg_objects += csg;
        }
        if (csg_objects > 1) {
            std::fprintf(stderr,
                         "shapesc: render: --shobj holds one object, and the model has %zu "
                         "with CSG: name it with --object\n",
                         csg_objects);
            return 2;
        }
    }
    // The objects drawn and their patches (bounded: the CSG objects' patches
    // drawn trimmed, which only count for the bounding sphere).
    std::vector<int> patches, bounded;
    bool any = false;
    for (const ir::Object& o : scene.objects) {
        if (!rq.object.empty() && o.name != rq.object) continue;
        any = true;
        std::vector<int> solids;
        bool csg = false;
        collect(scene, o.root, solids, csg);
        summary.csg |= csg;
        if (csg && !rq.untrimmed) {
            // Trimmed by its baked curves; its patches still count for the
            // bounding sphere.
            CsgDrawRequest cr;
            cr.model = rq.model;
            cr.object = o.name;
            cr.shobj = rq.shobj;
            cr.edge = rq.edge;
            cr.n = rq.n;
            CsgDrawSummary cds;
            std::string why;
            if (!csg_instances(cr, ds, cds, why)) {
                std::fprintf(stderr, "%s: error: object '%s': %s\n", where(o.loc).c_str(),
                             o.name.c_str(), why.c_str());
                return 1;
            }
            summary.trimmed_objects += 1;
            summary.csg_patches += cds.patches;
            summary.whole += cds.whole;
            summary.trimmed += cds.trimmed;
            summary.dropped += cds.dropped;
            summary.static_triangles += cds.static_triangles;
            summary.spans += cds.spans;
            summary.curve_points += cds.curve_points;
            summary.curve_seconds += cds.curve_seconds;
            summary.subdivide_seconds += cds.subdivide_seconds;
            bounded.insert(bounded.end(), cds.drawn.begin(), cds.drawn.end());
            continue;
        }
        if (csg)
            std::fprintf(stderr,
                         "shapesc: render: warning: object '%s' drawn untrimmed: its patches "
                         "uncut, not the CSG result\n",
                         o.name.c_str());
        for (int s : solids)
            for (int p : scene.solids[size_t(s)].patches) patches.push_back(p);
    }
    if (!any) {
        std::fprintf(stderr, "shapesc: render: %s\n",
                     rq.object.empty() ? "the model has no object"
                                       : ("no object named '" + rq.object + "'").c_str());
        return 1;
    }
    std::sort(patches.begin(), patches.end());
    patches.erase(std::unique(patches.begin(), patches.end()), patches.end());

    // Sampling triangles, and the bounding sphere from 9 x 9 points a patch.
    ds.n = rq.n;
    std::vector<tess::StaticMesh> meshes;
    std::vector<double> values; // PatchPoints' scratch
    std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    std::sort(bounded.begin(), bounded.end());
    std::vector<int> all = patches;
    all.insert(all.end(), bounded.begin(), bounded.end());
    for (int p : all) {
        const ir::Patch& patch = scene.patches[size_t(p)];
        tess::PatchDomain d;
        d.lo[0] = patch.u.lo, d.hi[0] = patch.u.hi, d.lo[1] = patch.v.lo, d.hi[1] = patch.v.hi;
        if (!std::binary_search(bounded.begin(), bounded.end(), p) ||
            std::binary_search(patches.begin(), patches.end(), p)) {
            meshes.push_back(tess::untrimmed(p, d));
            tess::subdivide(meshes.back(), tess::cut_count(meshes.back(), rq.edge), ds.instances);
        }
        PatchPoints points(scene.graph, patch, values);
        for (int i = 0; i <= 8; ++i)
            for (int j = 0; j <= 8; ++j) {
                const auto P = points.at(d.lo[0] + (d.hi[0] - d.lo[0]) * i / 8.0,
                                         d.lo[1] + (d.hi[1] - d.lo[1]) * j / 8.0);
                for (int k = 0; k < 3; ++k)
                    if (std::isfinite(P[k])) {
                        lo[k] = std::min(lo[k], P[k]);
                        hi[k] = std::max(hi[k], P[k]);
                    }
            }
    }
    double r2 = 0; // the bounding box's half diagonal, squared
    for (int k = 0; k < 3; ++k) {
        ds.center[k] = std::isfinite(lo[k]) ? 0.5 * (lo[k] + hi[k]) : 0.0;
        if (std::isfinite(lo[k])) r2 += 0.25 * (hi[k] - lo[k]) * (hi[k] - lo[k]);
    }
    ds.radius = r2 > 0 ? std::sqrt(r2) : 1.0;

    // The shaders.
    for (const back::Stage stage : {back::Stage::Vertex, back::Stage::Fragment}) {
        Request one = rq.model;
        one.target = Target::Glsl;
        one.stage = stage;
        const Result res = compile(one);
        if (!res.ok) {
            std::fputs(res.diagnostics.c_str(), stderr);
            return 1;
        }
        (stage == back::Stage::Vertex ? ds.vertex_glsl : ds.fragment_glsl) = res.text;
    }
    ds.curve_points = summary.curve_points;
    ds.curve_seconds = summary.curve_seconds;
    summary.patches = patches.size() + summary.csg_patches;
    for (const auto& m : meshes) summary.static_triangles += m.triangles.size();
    summary.radius = ds.radius;
    // The error of the NNN triangles (trimmed ones too; the NN1 strips along
    // the curves are not sampled).
    std::vector<tess::SamplingTriangle> sampled = ds.instances;
    for (const tess::ExplicitTriangle& e : ds.trimmed_nnn) sampled.push_back(e.t);
    estimate_error(scene, sampled, ds.n, 2048, summary);
    return 0;
}

int render(const RenderRequest& rq) {
    player::DrawScene ds;
    DrawSummary summary;
    if (const int status = prepare_draw(rq, ds, summary)) return status;
    player::Options po;
    po.width = rq.width;
    po.height = rq.height;
    po.wireframe = rq.wireframe;
    po.timed_frames = rq.timed_frames;
    po.view = summary.view;
    std::string error;
    player::Frame frame;
    player::Stats stats;
    if (!player::render_offscreen(ds, po, frame, stats, error)) {
        std::fprintf(stderr, "shapesc: render: %s\n", error.c_str());
        return 1;
    }
    if (!player::write_png(rq.output, frame, error)) {
        std::fprintf(stderr, "shapesc: render: %s\n", error.c_str());
        return 1;
    }
    const uint64_t statics = summary.static_triangles;
    std::printf("%s: %zu patch(es), %llu static triangles, %llu sampling triangles (edge %g), "
                "NNN mesh n=%d: %llu triangles; %s, %s\n",
                rq.model.input.c_str(), summary.patches, (unsigned long long)statics,
                (unsigned long long)stats.instances, rq.edge, rq.n,
                (unsigned long long)stats.triangles, stats.renderer.c_str(), stats.version.c_str());
    if (summary.trimmed_objects > 0)
        std::printf(
            "  CSG: %zu patches (%zu whole, %zu trimmed, %zu dropped), %zu spans, %llu curve "
            "points by Newton in %.1f ms, subdivision %.1f ms; %zu NNN and %zu NN1 "
            "instances\n",
            summary.csg_patches, summary.whole, summary.trimmed, summary.dropped, summary.spans,
            (unsigned long long)summary.curve_points, 1e3 * summary.curve_seconds,
            1e3 * summary.subdivide_seconds, ds.trimmed_nnn.size(), ds.trimmed_nn1.size());
    std::printf("  geometric error: max %.3g, mean %.3g (%.2g and %.2g of the bounding radius; "
                "%llu sampling triangles sampled)\n",
                summary.max_error, summary.mean_error, summary.max_error / summary.radius,
                summary.mean_error / summary.radius, (unsigned long long)summary.error_samples);
    if (stats.frames_timed > 0)
        std::printf("  %.2f ms per frame over %d frames (%.1f M triangles/s)\n", stats.ms_per_frame,
                    stats.frames_timed,
                    stats.ms_per_frame > 0 ? stats.triangles / (stats.ms_per_frame * 1e3) : 0.0);
    if (rq.check_edges) {
        // The vertex shader's own output, through transform feedback.
        player::Measurement m;
        player::Stats ms;
        player::Options one = po;
        one.width = one.height = 1;
        if (!player::measure_offscreen(ds, one, 0, true, m, ms, error)) {
            std::fprintf(stderr, "shapesc: render: %s\n", error.c_str());
            return 1;
        }
        // The curve points the CSG objects' instances give explicitly.
        std::vector<std::array<float, 3>> curve_points;
        for (const auto* list : {&ds.trimmed_nnn, &ds.trimmed_nn1})
            for (const tess::ExplicitTriangle& t : *list)
                for (int c = 0; c < 3; ++c)
                    if (t.mask & (1u << c))
                        curve_points.push_back({t.q[c][0], t.q[c][1], t.q[c][2]});
        const tess::EdgeReport e = tess::check_edges(m.captured, 6, &curve_points);
        std::printf("  edges: %llu, open %llu, on more than two triangles %llu, collapsed %llu "
                    "(the vertex shader's positions, matched bit for bit)\n",
                    (unsigned long long)e.edges, (unsigned long long)e.open,
                    (unsigned long long)e.overshared, (unsigned long long)e.degenerate);
        if (!curve_points.empty())
            std::printf("  open edges along the CSG curves (both ends curve points): %llu\n",
                        (unsigned long long)e.open_on_curves);
        for (const auto& o : e.open_samples)
            std::printf("    open: (%.7g, %.7g, %.7g) - (%.7g, %.7g, %.7g)\n", o[0], o[1], o[2],
                        o[3], o[4], o[5]);
        // Patches whose every captured vertex is one point: drawn as nothing
        // (a driver that runs the shader wrongly, or a patch that is a point).
        // The capture is batch by batch: the plain instances, the trimmed
        // NNN ones, the NN1 ones.
        std::map<int, std::array<float, 6>> box;
        size_t at = 0;
        auto scan = [&](int patch, size_t vertices) {
            auto& b = box.try_emplace(patch, std::array<float, 6>{INFINITY, INFINITY, INFINITY,
                                                                  -INFINITY, -INFINITY, -INFINITY})
                          .first->second;
            for (size_t v = 0; v < vertices && (at + 1) * 6 <= m.captured.size(); ++v, ++at)
                for (int c = 0; c < 3; ++c) {
                    const float x = m.captured[at * 6 + size_t(c)];
                    b[size_t(c)] = std::min(b[size_t(c)], x);
                    b[size_t(c) + 3] = std::max(b[size_t(c) + 3], x);
                }
        };
        const size_t nnn = 3 * size_t(ds.n) * size_t(ds.n), nn1 = 3 * (2 * size_t(ds.n) - 1);
        for (const auto& t : ds.instances) scan(t.patch, nnn);
        for (const auto& t : ds.trimmed_nnn) scan(t.t.patch, nnn);
        for (const auto& t : ds.trimmed_nn1) scan(t.t.patch, nn1);
        size_t points = 0;
        for (const auto& [patch, b] : box) points += !(b[3] > b[0] || b[4] > b[1] || b[5] > b[2]);
        std::printf("  patches drawn as a single point: %zu of %zu\n", points, box.size());
    }
    std::printf("  wrote %s (%dx%d)\n", rq.output.c_str(), frame.width, frame.height);
    return 0;
}

int view(const ViewRequest& vr) {
    player::DrawScene first;
    DrawSummary summary;
    if (const int status = prepare_draw(vr.render, first, summary)) return status;
    player::WindowOptions wo;
    wo.width = vr.render.width;
    wo.height = vr.render.height;
    wo.view = summary.view;
    wo.density = {vr.render.edge, vr.render.n};
    wo.wireframe = vr.render.wireframe;
    wo.frames = vr.frames;
    wo.screenshot = vr.screenshot;
    wo.title = "shapes view: " + std::filesystem::path(vr.render.model.input).filename().string();
    bool used_first = false;
    auto rebuild = [&](const player::Density& d, player::DrawScene& out, double& error,
                       std::string& why) {
        if (!used_first && d.edge == vr.render.edge && d.n == vr.render.n) {
            used_first = true;
            out = std::move(first);
            error = summary.max_error;
            return true;
        }
        RenderRequest rq = vr.render;
        rq.edge = d.edge;
        rq.n = d.n;
        DrawSummary s;
        if (prepare_draw(rq, out, s) != 0) {
            why = "the model no longer compiles";
            return false;
        }
        error = s.max_error;
        return true;
    };
    player::Stats stats;
    std::string error;
    if (!player::run_window(wo, rebuild, stats, error)) {
        std::fprintf(stderr, "shapesc: view: %s\n", error.c_str());
        return 1;
    }
    std::printf("%s: %d frame(s), %llu triangles, %.2f ms the last; %s, %s\n",
                vr.render.model.input.c_str(), stats.frames_timed,
                (unsigned long long)stats.triangles, stats.ms_per_frame, stats.renderer.c_str(),
                stats.version.c_str());
    if (!vr.screenshot.empty()) std::printf("  wrote %s\n", vr.screenshot.c_str());
    return 0;
}

} // namespace shapes::driver
