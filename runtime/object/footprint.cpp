// Byte accounting and the `shapesc info` report: data bytes per section and
// in total (the paper's Table 1 "data" column counts convergence regions,
// static domain triangles and splines; here every section is listed, so the
// curve and region descriptors the paper leaves implicit are visible too),
// plus the distribution of regions (paper Figs. 10 and 11) and, for a trimmed
// object, what its trimmed domains hold.
#include <cstdio>
#include <map>
#include <vector>

#include "format.hpp"

namespace shapes::shobj {

Footprint footprint(std::span<const SectionInfo> sections) {
    Footprint f;
    f.overhead = format::header_size + sections.size() * format::entry_size_bytes;
    for (const SectionInfo& s : sections) {
        f.sections.push_back(
            {section_name(s.kind) + (s.known ? "" : " (skipped)"), s.count, s.size});
        f.data += s.size;
    }
    f.total = f.overhead + f.data;
    return f;
}

RegionStats region_stats(const curve::CurveSet& curves) {
    RegionStats r;
    for (const curve::Curve& c : curves.curves) r.param_regions_per_curve.push_back(c.region_count);
    for (const curve::ParamRegion& p : curves.regions)
        r.conv_regions_per_param_region.push_back(p.conv_count);
    return r;
}

namespace {

void line(std::string& out, const char* fmt, auto... args) {
    char buf[512];
    std::snprintf(buf, sizeof buf, fmt, args...);
    out += buf;
}

// A histogram: how many owners (curves, regions) have each number of items.
void distribution(std::string& out, const char* what, const char* items, const char* owners,
                  const std::vector<uint32_t>& v) {
    if (v.empty()) {
        line(out, "%s: none\n", what);
        return;
    }
    std::map<uint32_t, uint64_t> hist;
    uint64_t sum = 0;
    for (uint32_t x : v) {
        ++hist[x];
        sum += x;
    }
    line(out, "%s: min %u, mean %.2f, max %u\n", what, hist.begin()->first,
         double(sum) / double(v.size()), hist.rbegin()->first);
    line(out, "  %8s %8s %7s\n", items, owners, "share");
    for (auto [value, n] : hist)
        line(out, "  %8u %8llu %6.1f%%\n", value, static_cast<unsigned long long>(n),
             100.0 * double(n) / double(v.size()));
}

// Pieces of curves joined across patch edges (Curve::prev/next): how many
// pieces have a link, and how many chains they form, open (from a piece with
// no prev to one with no next) or closed loops. The links are valid here
// (validate.cpp: mutual, in range), so every piece lies on one chain.
struct LinkStats {
    uint64_t linked = 0, open = 0, loops = 0;
};

LinkStats link_stats(const curve::CurveSet& cs) {
    LinkStats s;
    const size_t n = cs.curves.size();
    std::vector<bool> seen(n, false);
    for (size_t i = 0; i < n; ++i) {
        const curve::Curve& c = cs.curves[i];
        if (c.prev == curve::no_curve && c.next == curve::no_curve) continue;
        ++s.linked;
        if (c.prev == curve::no_curve) ++s.open; // the start of an open chain
    }
    // What is linked and not on an open chain lies on a loop.
    for (size_t i = 0; i < n; ++i) {
        if (seen[i] || cs.curves[i].prev != curve::no_curve) continue;
        for (size_t j = i; j != curve::no_curve && j < n && !seen[j]; j = cs.curves[j].next)
            seen[j] = true;
    }
    for (size_t i = 0; i < n; ++i) {
        if (seen[i]) continue;
        ++s.loops;
        for (size_t j = i; j != curve::no_curve && j < n && !seen[j]; j = cs.curves[j].next)
            seen[j] = true;
    }
    return s;
}

} // namespace

std::string info_report(const Loaded& loaded) {
    const Object& obj = loaded.object;
    const curve::CurveSet& cs = obj.curves;
    std::string out;
    line(out, "object %s\n", obj.object_name.empty() ? "(unnamed)" : obj.object_name.c_str());
    line(out, "module %s, code hash 0x%016llx, %u CSG pairs\n", obj.identity.module.c_str(),
         static_cast<unsigned long long>(obj.identity.code_hash), obj.identity.pair_count);
    line(out, "format %u.%u, %llu bytes\n", unsigned(format_major), unsigned(loaded.minor),
         static_cast<unsigned long long>(loaded.file_size));
    line(out, "frame: scale %.17g, origin (%.17g, %.17g, %.17g)\n\n", cs.scale, cs.origin[0],
         cs.origin[1], cs.origin[2]);

    const Footprint f = footprint(loaded.sections);
    line(out, "%-24s %10s %10s\n", "section", "count", "bytes");
    for (const Footprint::Section& s : f.sections)
        line(out, "%-24s %10llu %10llu\n", s.name.c_str(), static_cast<unsigned long long>(s.count),
             static_cast<unsigned long long>(s.bytes));
    line(out, "%-24s %10s %10llu\n", "data", "", static_cast<unsigned long long>(f.data));
    line(out, "%-24s %10s %10llu\n", "header and table", "",
         static_cast<unsigned long long>(f.overhead));
    line(out, "%-24s %10s %10llu\n\n", "total", "", static_cast<unsigned long long>(f.total));

    uint64_t closed = 0;
    for (const curve::Curve& c : cs.curves) closed += c.closed;
    const LinkStats links = link_stats(cs);
    line(out,
         "curves: %zu (%llu closed), parameterization regions: %zu, convergence regions: %zu\n",
         cs.curves.size(), static_cast<unsigned long long>(closed), cs.regions.size(),
         cs.conv.size());
    line(out, "linked pieces: %llu, in %llu open chains and %llu closed loops\n",
         static_cast<unsigned long long>(links.linked), static_cast<unsigned long long>(links.open),
         static_cast<unsigned long long>(links.loops));
    const RegionStats st = region_stats(cs);
    distribution(out, "parameterization regions per curve", "regions", "curves",
                 st.param_regions_per_curve);
    distribution(out, "convergence regions per parameterization region", "conv", "regions",
                 st.conv_regions_per_param_region);
    const trim::TrimSet& t = obj.trim;
    if (!t.empty()) {
        uint64_t states[3] = {}, curve_triangles = 0;
        for (const trim::PatchTrim& p : t.patches)
            if (uint8_t(p.state) < 3) ++states[uint8_t(p.state)];
        for (const trim::Triangle& tri : t.triangles) curve_triangles += tri.span != trim::none;
        line(out,
             "trim: %zu patches (%llu dropped, %llu whole, %llu trimmed), %zu vertices, %zu "
             "triangles (%llu curve triangles), %zu curve vertices, %zu spans\n",
             t.patches.size(), static_cast<unsigned long long>(states[0]),
             static_cast<unsigned long long>(states[1]), static_cast<unsigned long long>(states[2]),
             t.vertices.size(), t.triangles.size(),
             static_cast<unsigned long long>(curve_triangles), t.curve_vertices.size(),
             t.spans.size());
    }
    return out;
}

} // namespace shapes::shobj
