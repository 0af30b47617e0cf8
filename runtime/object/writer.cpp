// The .shobj writer: lays out the sections (format.hpp), validates the
// object against the reader's invariants, encodes every value byte by byte
// and back-patches the checksum. Its output is exactly what read() accepts:
// the round-trip tests compare both directions.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "format.hpp"

namespace shapes::shobj {

using namespace format;

namespace {

// What the layout and the encoder both need: the bounds, which of them are
// narrow, the links the curve words do not give, the wide starts.
struct Encoding {
    std::vector<double> values;
    std::vector<uint8_t> kinds; // the value kinds bitmap
    uint64_t narrow = 0, wide = 0;
    LinkCode links;
    std::vector<uint32_t> wide_starts;
    std::vector<uint32_t> sloped;
};

Encoding encode(const curve::CurveSet& cs) {
    Encoding e;
    e.values = bounds(cs);
    e.kinds.assign((e.values.size() + 7) / 8, 0);
    for (size_t b = 0; b < e.values.size(); ++b) {
        if (narrow(e.values[b])) {
            ++e.narrow;
        } else {
            ++e.wide;
            e.kinds[b / 8] |= uint8_t(1u << (b % 8));
        }
    }
    e.links = encode_links(cs);
    e.wide_starts = wide_starts(cs);
    e.sloped = sloped(cs);
    return e;
}

std::vector<SectionInfo> layout(const Object& object, const Encoding& e) {
    const curve::CurveSet& cs = object.curves;
    const std::pair<SectionKind, uint64_t> counts[] = {
        {SectionKind::identity, object.identity.module.size()},
        {SectionKind::frame, 1},
        {SectionKind::curves, cs.curves.size()},
        {SectionKind::param_regions, cs.regions.size()},
        {SectionKind::conv_regions, cs.conv.size()},
        {SectionKind::spline, object.spline.size()},
        {SectionKind::trim_patches, object.trim.patches.size()},
        {SectionKind::curve_links, e.links.others.size()},
        {SectionKind::object_name, object.object_name.size()},
        {SectionKind::value_kinds, e.kinds.size()},
        {SectionKind::wide_starts, e.wide_starts.size()},
        {SectionKind::narrow_values, e.narrow},
        {SectionKind::wide_values, e.wide},
        {SectionKind::start_slopes, e.sloped.size()},
        {SectionKind::trim_vertices, object.trim.vertices.size()},
        {SectionKind::trim_triangles, object.trim.triangles.size()},
        {SectionKind::curve_vertices, object.trim.curve_vertices.size()},
        {SectionKind::curve_spans, object.trim.spans.size()},
    };
    // Start slopes only where there are some, the trim sections only with
    // trim (a 2.0 file otherwise). A TrimSet with records but no patches is
    // invalid; its sections are laid out so that its error has a place.
    const trim::TrimSet& t = object.trim;
    const bool trimmed = !t.patches.empty() || !t.vertices.empty() || !t.triangles.empty() ||
                         !t.curve_vertices.empty() || !t.spans.empty();
    auto absent = [&](SectionKind kind) {
        if (kind == SectionKind::start_slopes) return e.sloped.empty();
        return is_trim_kind(kind) && !trimmed;
    };
    size_t n_sections = 0;
    for (auto [kind, count] : counts) n_sections += !absent(kind);
    std::vector<SectionInfo> sections;
    uint64_t offset = header_size + n_sections * entry_size_bytes;
    for (auto [kind, count] : counts) {
        if (absent(kind)) continue;
        const KindInfo* k = find_kind(uint32_t(kind));
        uint64_t size = k->record ? count * k->record : identity_fixed + count;
        sections.push_back({uint32_t(kind), k->flags, offset, size, count, true});
        offset += size;
    }
    return sections;
}

} // namespace

std::vector<SectionInfo> layout(const Object& object) {
    // Counts and ranges may be inconsistent here (validate() lays out an
    // object it then refuses): bounds() is read only when the regions'
    // ranges follow each other inside `conv` (else overlapping ranges could
    // make it quadratic), and the layout is only used to place an error.
    const curve::CurveSet& cs = object.curves;
    uint64_t next = 0;
    bool ranges_fit = true;
    for (const curve::ParamRegion& r : cs.regions) {
        ranges_fit &= r.first_conv == next;
        next += r.conv_count;
    }
    ranges_fit &= next <= cs.conv.size();
    if (ranges_fit) return layout(object, encode(cs));
    Encoding e;
    e.links = encode_links(cs);
    e.wide_starts = wide_starts(cs);
    e.sloped = sloped(cs);
    return layout(object, e);
}

Result<std::vector<uint8_t>> write(const Object& object) {
    if (std::optional<Flaw> flaw = find_flaw(object))
        return Error{flaw_offset(*flaw, layout(object)), "not written: " + flaw->message};
    const Encoding e = encode(object.curves);
    const std::vector<SectionInfo> sections = layout(object, e);

    const uint64_t total = sections.back().offset + sections.back().size;
    std::vector<uint8_t> out;
    out.reserve(total);
    out.insert(out.end(), std::begin(magic), std::end(magic));
    put_u16(out, format_major);
    put_u64(out, 0); // checksum, patched below
    // The lowest minor version that defines every section written: 2.1
    // added the start slopes, 2.2 the trim sections.
    uint16_t minor = 0;
    if (!e.sloped.empty()) minor = 1;
    if (!object.trim.empty()) minor = 2;
    put_u16(out, minor);
    put_u16(out, 0); // header flags
    put_u32(out, uint32_t(sections.size()));
    put_u64(out, total);
    for (const SectionInfo& s : sections) {
        put_u32(out, s.kind);
        put_u32(out, s.flags);
        put_u64(out, s.offset);
        put_u64(out, s.size);
        put_u64(out, s.count);
    }

    const Identity& id = object.identity;
    put_u64(out, id.code_hash);
    put_u32(out, id.pair_count);
    out.insert(out.end(), id.module.begin(), id.module.end());

    // find_flaw has checked the ranges are in order, the counts fit their
    // bits and the links agree, so counts and next links describe them.
    const curve::CurveSet& cs = object.curves;
    put_f64(out, cs.scale);
    for (double o : cs.origin) put_f64(out, o);
    for (size_t i = 0; i < cs.curves.size(); ++i) {
        const curve::Curve& c = cs.curves[i];
        put_u32(out, c.pair);
        put_u32(out, (c.region_count << curve_count_shift) | e.links.bits[i] |
                         (c.closed ? curve_closed : 0));
    }
    for (const curve::ParamRegion& r : cs.regions)
        put_u32(out, uint32_t(r.var) | (r.conv_count << region_count_shift));
    for (const curve::ConvergenceRegion& v : cs.conv) {
        const bool n = narrow(v.start);
        for (double x : v.start) put_f32(out, n ? static_cast<float>(x) : 0.0f);
    }
    for (double d : object.spline) put_f64(out, d);
    const trim::TrimSet& t = object.trim;
    for (const trim::PatchTrim& p : t.patches) {
        put_u32(out, p.patch);
        out.push_back(uint8_t(p.state));
        out.push_back(p.flip ? 1 : 0);
        put_u32(out, p.vertex_count);
        put_u32(out, p.triangle_count);
    }
    for (auto [from, next] : e.links.others) {
        put_u32(out, from);
        put_u32(out, next);
    }
    out.insert(out.end(), object.object_name.begin(), object.object_name.end());
    out.insert(out.end(), e.kinds.begin(), e.kinds.end());
    for (uint32_t k : e.wide_starts) {
        put_u32(out, k);
        for (double x : cs.conv[k].start) put_f64(out, x);
    }
    for (double v : e.values)
        if (narrow(v)) put_f32(out, static_cast<float>(v));
    for (double v : e.values)
        if (!narrow(v)) put_f64(out, v);
    for (uint32_t k : e.sloped) {
        put_u32(out, k);
        for (double x : cs.conv[k].slope) put_f32(out, static_cast<float>(x));
    }
    for (const trim::Vertex& v : t.vertices) {
        for (double x : v.uv) put_f64(out, x);
        put_u32(out, v.curve_vertex);
    }
    for (const trim::Triangle& tri : t.triangles) {
        for (uint32_t v : tri.v) put_u32(out, v);
        put_u32(out, tri.span);
        out.push_back(uint8_t((tri.forward ? triangle_forward : 0) |
                              (tri.side ? triangle_side : 0) | (tri.flip ? triangle_flip : 0)));
    }
    for (const trim::CurveVertex& c : t.curve_vertices) {
        put_u32(out, c.region);
        put_f64(out, c.t);
        for (double x : c.u) put_f64(out, x);
        for (double x : c.p) put_f64(out, x);
    }
    for (const trim::Span& sp : t.spans) {
        put_u32(out, sp.region);
        put_f64(out, sp.t0);
        put_f64(out, sp.t1);
        put_u32(out, sp.v0);
        put_u32(out, sp.v1);
    }

    if (out.size() != total)
        return Error{out.size(), "internal error: wrote " + std::to_string(out.size()) +
                                     " bytes, the layout has " + std::to_string(total)};
    poke(out, at_checksum, file_checksum(out.data(), out.size()), 8);
    return out;
}

std::optional<Error> write_file(const std::string& path, const Object& object) {
    Result<std::vector<uint8_t>> bytes = write(object);
    if (!bytes) return Error{bytes.error().offset, path + ": " + bytes.error().message};
    // Write beside the target and rename, so a failed write never leaves a
    // truncated object where a good one was.
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (f)
            f.write(reinterpret_cast<const char*>(bytes->data()), std::streamsize(bytes->size()));
        if (!f || !f.flush()) return Error{0, tmp + ": cannot write: " + std::strerror(errno)};
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) return Error{0, path + ": cannot write: " + ec.message()};
    return std::nullopt;
}

} // namespace shapes::shobj
