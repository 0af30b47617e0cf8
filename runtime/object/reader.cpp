// The .shobj reader. It trusts nothing: every value is checked before it is
// used, in the order a corrupted or foreign file is best explained by --
// magic, version, size, checksum, table, per-section sizes, then the decoded
// data's invariants (validate.cpp). A refusal names what is wrong and the
// byte offset it is about.
//
// Bounds: every load goes through Bytes, whose accessors are only reached
// after the range they read has been checked against the file size, and which
// check again so that a mistake here is a refusal, not an overrun. Sizes are
// compared by subtraction (size <= total - offset), never by an addition that
// could wrap, and every element count is checked against its section's byte
// size before anything is allocated, so an allocation is at most 8 times the
// file's size (a 4-byte region record decodes to a 32-byte ParamRegion, a
// 12-byte convergence region to 40 bytes; the trim records decode to little
// more than their size); read_file takes files up to 64 MiB.
#include <fstream>
#include <new>

#include "format.hpp"

namespace shapes::shobj {

using namespace format;

namespace {

// A bounds-checked view: a read outside it yields zeros and sets `overrun`.
struct Bytes {
    std::span<const uint8_t> data;
    bool overrun = false;
    const uint8_t* at(uint64_t offset, uint64_t n) {
        if (offset > data.size() || n > data.size() - offset) {
            overrun = true;
            return nullptr;
        }
        return data.data() + offset;
    }
    uint64_t get(uint64_t offset, int n) {
        const uint8_t* p = at(offset, uint64_t(n));
        return p ? load(p, n) : 0;
    }
    uint16_t u16(uint64_t offset) { return uint16_t(get(offset, 2)); }
    uint32_t u32(uint64_t offset) { return uint32_t(get(offset, 4)); }
    uint64_t u64(uint64_t offset) { return get(offset, 8); }
    double f64(uint64_t offset) { return std::bit_cast<double>(get(offset, 8)); }
    float f32(uint64_t offset) { return std::bit_cast<float>(uint32_t(get(offset, 4))); }
};

std::string str(uint64_t v) {
    return std::to_string(v);
}

std::string hex(uint64_t v) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
    return buf;
}

std::string entry_name(uint64_t i, uint32_t kind) {
    return "section " + str(i) + " (" + section_name(kind) + ")";
}

Result<Loaded> read_checked(std::span<const uint8_t> file) {
    Bytes b{file};
    const uint64_t size = file.size();

    for (uint64_t i = 0; i < sizeof magic && i < size; ++i)
        if (file[i] != magic[i])
            return Error{i, "not a .shobj file (it does not start with \"SHOBJ\\0\")"};
    if (size < at_major + 2)
        return Error{size, "truncated: " + str(size) +
                               " bytes, too short for the magic and the format version"};
    const uint16_t major = b.u16(at_major);
    if (major == 0) return Error{at_major, "format version 0 does not exist"};
    if (major > format_major)
        return Error{at_major, "made by a newer shapes (format " + str(major) +
                                   ", this reader reads format " + str(format_major) + ")"};
    if (major < format_major)
        return Error{at_major, "made by an older shapes (format " + str(major) +
                                   ", this reader reads format " + str(format_major) +
                                   "): bake the model again with this shapesc"};
    if (size < header_size)
        return Error{size,
                     "truncated: " + str(size) + " bytes, the header alone is " + str(header_size)};

    const uint64_t total = b.u64(at_total_size);
    if (total > size)
        return Error{size, "truncated: the header says the file is " + str(total) +
                               " bytes, but it ends after " + str(size)};
    if (total < size)
        return Error{total, str(size - total) + " bytes follow the end of the object (byte " +
                                str(total) + ", from the header's total size)"};
    const uint64_t stored = b.u64(at_checksum), computed = file_checksum(file.data(), size);
    if (stored != computed)
        return Error{at_checksum, "checksum mismatch: the header holds " + hex(stored) +
                                      ", bytes " + str(checksum_from) + ".." + str(size) +
                                      " give " + hex(computed) + " (the file is corrupted)"};

    Loaded loaded;
    loaded.minor = b.u16(at_minor);
    loaded.file_size = size;
    if (uint16_t flags = b.u16(at_flags))
        return Error{at_flags, "unknown header flags " + str(flags) + " (format " + str(major) +
                                   "." + str(loaded.minor) + " defines none)"};

    const uint64_t n = b.u32(at_section_count);
    const uint64_t table_end = header_size + n * entry_size_bytes; // n < 2^32: no wrap
    if (table_end > total)
        return Error{at_section_count, "section count " + str(n) + " needs a table up to byte " +
                                           str(table_end) + ", past the end of the file (" +
                                           str(total) + ")"};

    // The table: contiguous sections in table order, known kinds at most once
    // and with their defined flags, sizes that agree with the counts.
    // by_kind[k]: 1 + the index in loaded.sections of known kind k, 0 if absent.
    size_t by_kind[std::size(known_kinds)] = {};
    uint64_t expect = table_end;
    for (uint64_t i = 0; i < n; ++i) {
        const uint64_t e = header_size + i * entry_size_bytes;
        SectionInfo s;
        s.kind = b.u32(e + entry_kind);
        s.flags = b.u32(e + entry_flags);
        s.offset = b.u64(e + entry_offset);
        s.size = b.u64(e + entry_size);
        s.count = b.u64(e + entry_count);
        const std::string name = entry_name(i, s.kind);
        if (s.flags & ~section_required)
            return Error{e + entry_flags, name + ": unknown flags " + str(s.flags)};
        if (s.offset != expect)
            return Error{e + entry_offset, name + " starts at byte " + str(s.offset) +
                                               ", but must start at " + str(expect) +
                                               ", where the one before it ends"};
        if (s.size > total - s.offset)
            return Error{e + entry_size, name + ": " + str(s.size) + " bytes from byte " +
                                             str(s.offset) + " run past the end of the file (" +
                                             str(total) + ")"};
        expect = s.offset + s.size;

        const KindInfo* k = find_kind(s.kind);
        s.known = k != nullptr;
        if (!k) {
            if (s.flags & section_required)
                return Error{e + entry_kind,
                             name +
                                 " is required, but this reader does not know the kind "
                                 "(made by a newer shapes? this reader reads format " +
                                 str(format_major) + "." + str(format_minor) + ")"};
            loaded.sections.push_back(s); // skipped: optional and unknown
            continue;
        }
        if (s.flags != k->flags)
            return Error{e + entry_flags, name + ": flags " + str(s.flags) + ", format " +
                                              str(major) + " defines " + str(k->flags)};
        size_t& slot = by_kind[k - known_kinds];
        if (slot)
            return Error{e + entry_kind, name + ": a second " + section_name(s.kind) + " section"};
        if (k->record) {
            if (s.count > s.size / k->record || s.count * k->record != s.size)
                return Error{e + entry_count, name + ": " + str(s.count) + " elements of " +
                                                  str(k->record) + " bytes do not make its " +
                                                  str(s.size) + " bytes"};
        } else {
            if (s.size < identity_fixed || s.count != s.size - identity_fixed)
                return Error{e + entry_count, name + ": " + str(s.size) + " bytes cannot hold " +
                                                  str(identity_fixed) + " + a " + str(s.count) +
                                                  "-byte module name"};
        }
        if (s.kind == uint32_t(SectionKind::frame) && s.count != 1)
            return Error{e + entry_count, name + ": " + str(s.count) + " frames, must be 1"};
        loaded.sections.push_back(s);
        slot = loaded.sections.size();
    }
    if (expect != total)
        return Error{expect, "bytes " + str(expect) + ".." + str(total) +
                                 " follow the last section and belong to none"};
    for (const KindInfo& k : known_kinds)
        if (k.must_exist && !by_kind[&k - known_kinds])
            return Error{header_size, "no " + std::string(k.name) + " section"};

    auto section = [&](SectionKind kind) -> const SectionInfo* {
        size_t slot = by_kind[find_kind(uint32_t(kind)) - known_kinds];
        return slot ? &loaded.sections[slot - 1] : nullptr;
    };
    auto table_count = [&](const SectionInfo* s) {
        const uint64_t i = uint64_t(s - loaded.sections.data());
        return header_size + i * entry_size_bytes + entry_count;
    };
    // The trim sections: all five or none, and then at least one patch (an
    // object without trim is written without them).
    const SectionInfo* trim_s = section(SectionKind::trim_patches);
    for (SectionKind k : trim_kinds)
        if (!section(k) != !trim_s)
            return Error{header_size,
                         trim_s ? "trim patches, but no " + section_name(uint32_t(k)) + " section"
                                : "a " + section_name(uint32_t(k)) +
                                      " section, but no trim patches section"};
    if (trim_s && trim_s->count == 0)
        return Error{table_count(trim_s), "the trim patches section holds no patches (an object "
                                          "without trim has no trim sections)"};

    // Decode. Every section lies inside the file and its count matches its
    // size, so the loads below stay inside it.
    Object& obj = loaded.object;
    curve::CurveSet& cs = obj.curves;
    {
        const SectionInfo* s = section(SectionKind::identity);
        obj.identity.code_hash = b.u64(s->offset);
        obj.identity.pair_count = b.u32(s->offset + 8);
        if (const uint8_t* p = b.at(s->offset + identity_fixed, s->count))
            obj.identity.module.assign(reinterpret_cast<const char*>(p), s->count);
    }
    {
        const SectionInfo* s = section(SectionKind::frame);
        cs.scale = b.f64(s->offset);
        for (int k = 0; k < 3; ++k) cs.origin[k] = b.f64(s->offset + 8 + 8 * k);
    }
    // Ranges from counts. A count is below 2^30 and there are fewer than
    // 2^32 of them, so the 64-bit sums cannot wrap; each is checked against
    // the next section's count before it is stored.
    const SectionInfo* curves_s = section(SectionKind::curves);
    std::vector<uint64_t> run_start; // per curve: the first curve of its run
    const SectionInfo* regions_s = section(SectionKind::param_regions);
    const SectionInfo* conv_s = section(SectionKind::conv_regions);
    {
        const SectionInfo* s = curves_s;
        cs.curves.resize(s->count);
        run_start.resize(s->count);
        uint64_t first = 0, run = 0; // run: the first curve of curve i's run
        for (uint64_t i = 0; i < s->count; ++i) {
            const uint64_t r = s->offset + i * curve_bytes;
            curve::Curve& c = cs.curves[i];
            c.pair = b.u32(r + curve_pair);
            const uint32_t word = b.u32(r + curve_word);
            c.closed = word & curve_closed;
            c.region_count = word >> curve_count_shift;
            auto at = [&](std::string m) {
                return Error{r + curve_word, "curve " + str(i) + ": " + m};
            };
            if (c.region_count == 0) return at("has no parameterization regions");
            if (first + c.region_count > regions_s->count)
                return at("parameterization regions " + str(first) + " + " + str(c.region_count) +
                          " run past the " + str(regions_s->count) + " there are");
            c.first_region = uint32_t(first);
            first += c.region_count;
            // Links from the word: to the following curve, or back to the
            // first of the run (which is not this curve: that would be a
            // link to itself).
            if (i > 0 && !(cs.curves[i - 1].next == i)) run = i;
            run_start[i] = run;
            if ((word & curve_next_follows) && (word & curve_closes_run))
                return at("both link bits set");
            if (word & curve_next_follows) {
                if (i + 1 == s->count) return at("the last curve links to the following one");
                c.next = uint32_t(i + 1);
            }
            if (word & curve_closes_run) {
                if (run == i) return at("closes a run of pieces it alone is in");
                c.next = uint32_t(run);
                cs.curves[run].prev = uint32_t(i);
            }
            if (i > 0 && cs.curves[i - 1].next == i) c.prev = uint32_t(i - 1);
        }
        if (first != regions_s->count)
            return Error{table_count(regions_s), "the curves hold " + str(first) +
                                                     " parameterization regions, the section " +
                                                     str(regions_s->count)};
    }
    {
        // The other links, ascending by curve, to curves whose prev is free,
        // from curves whose word gives no next.
        const SectionInfo* s = section(SectionKind::curve_links);
        uint64_t after = 0; // the lowest curve the next record may name
        for (uint64_t e = 0; e < s->count; ++e) {
            const uint64_t r = s->offset + e * link_bytes;
            const uint64_t from = b.u32(r + link_curve), to = b.u32(r + link_next);
            const std::string name = "link " + str(e) + ": ";
            if (from >= cs.curves.size() || from < after)
                return Error{r + link_curve,
                             name + "curve " + str(from) +
                                 (from >= cs.curves.size()
                                      ? ", but there are " + str(cs.curves.size()) + " curves"
                                      : std::string(", not after the link before it"))};
            after = from + 1;
            if (to >= cs.curves.size())
                return Error{r + link_next, name + "next is curve " + str(to) + ", but there are " +
                                                str(cs.curves.size()) + " curves"};
            if (cs.curves[from].next != curve::no_curve)
                return Error{r + link_curve,
                             name + "curve " + str(from) + "'s word already gives its next"};
            if (cs.curves[to].prev != curve::no_curve)
                return Error{r + link_next, name + "curve " + str(to) + " already has a prev"};
            if (to == run_start[from] && to != from)
                return Error{r + link_next, name + "curve " + str(from) + "'s link back to curve " +
                                                str(to) +
                                                ", the first of its run, is its word's bit"};
            if (to == from + 1 || to == from)
                return Error{r + link_next,
                             name + (to == from
                                         ? std::string("links curve ") + str(from) + " to itself"
                                         : "curve " + str(from) +
                                               "'s next is the following curve: that is "
                                               "its word's bit")};
            cs.curves[from].next = uint32_t(to);
            cs.curves[to].prev = uint32_t(from);
        }
    }
    {
        const SectionInfo* s = regions_s;
        cs.regions.resize(s->count);
        uint64_t first = 0;
        for (uint64_t j = 0; j < s->count; ++j) {
            const uint64_t r = s->offset + j * param_region_bytes;
            curve::ParamRegion& p = cs.regions[j];
            const uint32_t word = b.u32(r + region_word);
            p.var = uint8_t(word & 3);
            p.conv_count = word >> region_count_shift;
            if (p.conv_count == 0)
                return Error{r + region_word,
                             "parameterization region " + str(j) + ": has no convergence regions"};
            if (first + p.conv_count > conv_s->count)
                return Error{r + region_word, "parameterization region " + str(j) +
                                                  ": convergence regions " + str(first) + " + " +
                                                  str(p.conv_count) + " run past the " +
                                                  str(conv_s->count) + " there are"};
            p.first_conv = uint32_t(first);
            first += p.conv_count;
        }
        if (first != conv_s->count)
            return Error{table_count(conv_s), "the parameterization regions hold " + str(first) +
                                                  " convergence regions, the section " +
                                                  str(conv_s->count)};
    }
    {
        const SectionInfo* s = conv_s;
        cs.conv.resize(s->count);
        for (uint64_t k = 0; k < s->count; ++k) {
            const uint64_t r = s->offset + k * conv_region_bytes;
            for (int d = 0; d < 3; ++d) {
                const float x = b.f32(r + conv_start + 4 * uint64_t(d));
                if (!std::isfinite(x))
                    return Error{r + conv_start + 4 * uint64_t(d),
                                 "convergence region " + str(k) + ": start[" + str(uint64_t(d)) +
                                     "] is not finite"};
                cs.conv[k].start[d] = x;
            }
        }
    }
    {
        // The bounds: which kind each is, then the values in order.
        const SectionInfo* kinds = section(SectionKind::value_kinds);
        const SectionInfo* nv = section(SectionKind::narrow_values);
        const SectionInfo* wv = section(SectionKind::wide_values);
        const uint64_t n_bounds = cs.regions.size() + cs.conv.size();
        if (kinds->count != (n_bounds + 7) / 8)
            return Error{table_count(kinds), str(kinds->count) + " bytes of value kinds for " +
                                                 str(n_bounds) + " bounds (one bit each)"};
        uint64_t wide = 0;
        for (uint64_t v = 0; v < kinds->count * 8; ++v) {
            const bool bit = (b.get(kinds->offset + v / 8, 1) >> (v % 8)) & 1;
            if (v >= n_bounds && bit)
                return Error{kinds->offset + v / 8,
                             "value kinds: bit " + str(v % 8) + " is past the last bound"};
            wide += bit;
        }
        if (wv->count != wide || nv->count != n_bounds - wide)
            return Error{table_count(wv->count != wide ? wv : nv),
                         str(nv->count) + " narrow and " + str(wv->count) +
                             " wide values, but the value kinds say " + str(n_bounds - wide) +
                             " and " + str(wide)};
        uint64_t v = 0, in = 0, iw = 0;
        auto next = [&]() -> Result<double> {
            const bool is_wide = (b.get(kinds->offset + v / 8, 1) >> (v % 8)) & 1;
            ++v;
            if (!is_wide) {
                const uint64_t at = nv->offset + narrow_value_bytes * in++;
                const float x = b.f32(at);
                if (!std::isfinite(x))
                    return Error{at, "narrow value " + str(in - 1) + " is not finite"};
                return double(x);
            }
            const uint64_t at = wv->offset + wide_value_bytes * iw++;
            const double x = b.f64(at);
            if (narrow(x))
                return Error{at, "wide value " + str(iw - 1) +
                                     " is exact in binary32, so it belongs in narrow values"};
            return x;
        };
        for (curve::ParamRegion& p : cs.regions) {
            Result<double> lo = next();
            if (!lo) return lo.error();
            p.lo = *lo;
            for (uint32_t i = 0; i < p.conv_count; ++i) {
                curve::ConvergenceRegion& c = cs.conv[p.first_conv + i];
                c.lo = i == 0 ? p.lo : cs.conv[p.first_conv + i - 1].hi;
                if (i + 1 < p.conv_count) {
                    Result<double> split = next();
                    if (!split) return split.error();
                    c.hi = *split;
                }
            }
            Result<double> hi = next();
            if (!hi) return hi.error();
            p.hi = *hi;
            cs.conv[p.first_conv + p.conv_count - 1].hi = p.hi;
        }
    }
    // Entry e of a table keyed by convergence region (wide starts, start
    // slopes): its index k at byte `at`, strictly after the entry before.
    auto region_index = [&](const char* what, uint64_t e, uint64_t at, uint64_t k,
                            uint64_t& next) -> std::optional<Error> {
        if (k >= next && k < cs.conv.size()) {
            next = k + 1;
            return std::nullopt;
        }
        return Error{at,
                     std::string(what) + " " + str(e) + ": convergence region " + str(k) +
                         (k >= cs.conv.size() ? ", but there are " + str(cs.conv.size())
                                              : std::string(", not after the entry before it"))};
    };
    if (const SectionInfo* s = section(SectionKind::wide_starts)) {
        uint64_t next = 0; // the lowest index the next entry may have
        for (uint64_t e = 0; e < s->count; ++e) {
            const uint64_t r = s->offset + e * wide_start_bytes;
            const uint64_t k = b.u32(r + wide_index);
            if (std::optional<Error> bad = region_index("wide start", e, r + wide_index, k, next))
                return *bad;
            const uint64_t narrow_at = conv_s->offset + k * conv_region_bytes;
            if (const uint8_t* p = b.at(narrow_at, conv_region_bytes))
                for (uint64_t i = 0; i < conv_region_bytes; ++i)
                    if (p[i])
                        return Error{narrow_at + i,
                                     "convergence region " + str(k) +
                                         ": its start is in wide starts, so its three floats must "
                                         "be 0"};
            std::array<double, 3>& start = cs.conv[k].start;
            for (int d = 0; d < 3; ++d) start[d] = b.f64(r + wide_start + 8 * uint64_t(d));
            if (narrow(start))
                return Error{r + wide_start, "wide start " + str(e) + ": convergence region " +
                                                 str(k) +
                                                 "'s start is exact in binary32, so it belongs in "
                                                 "the conv regions section"};
        }
    }
    if (const SectionInfo* s = section(SectionKind::start_slopes)) {
        uint64_t next = 0; // the lowest index the next entry may have
        for (uint64_t e = 0; e < s->count; ++e) {
            const uint64_t r = s->offset + e * start_slope_bytes;
            const uint64_t k = b.u32(r + slope_index);
            if (std::optional<Error> bad = region_index("start slope", e, r + slope_index, k, next))
                return *bad;
            std::array<double, 3>& slope = cs.conv[k].slope;
            for (int d = 0; d < 3; ++d) slope[d] = b.f32(r + slope_value + 4 * uint64_t(d));
            if (!has_slope(cs.conv[k]))
                return Error{r + slope_value, "start slope " + str(e) + ": convergence region " +
                                                  str(k) + "'s slope is 0, so it has no entry"};
        }
    }
    if (const SectionInfo* s = section(SectionKind::spline)) {
        obj.spline.resize(s->count);
        for (uint64_t j = 0; j < s->count; ++j) obj.spline[j] = b.f64(s->offset + 8 * j);
    }
    if (trim_s) {
        // The trim: counts to ranges, as for the curves; the two flag bytes
        // must be the bools' encodings, so that an object has one file.
        trim::TrimSet& t = obj.trim;
        const SectionInfo* vs = section(SectionKind::trim_vertices);
        const SectionInfo* ts = section(SectionKind::trim_triangles);
        const SectionInfo* cvs = section(SectionKind::curve_vertices);
        const SectionInfo* ss = section(SectionKind::curve_spans);
        t.patches.resize(trim_s->count);
        uint64_t first_vertex = 0, first_triangle = 0;
        for (uint64_t i = 0; i < trim_s->count; ++i) {
            const uint64_t r = trim_s->offset + i * trim_patch_bytes;
            trim::PatchTrim& p = t.patches[i];
            const std::string name = "trim patch " + str(i) + ": ";
            p.patch = b.u32(r + patch_index);
            p.state = trim::State(b.get(r + patch_state, 1)); // checked with the invariants
            const uint64_t flip = b.get(r + patch_flip, 1);
            if (flip > 1)
                return Error{r + patch_flip, name + "flip is " + str(flip) + ", not 0 or 1"};
            p.flip = flip;
            p.vertex_count = b.u32(r + patch_vertex_count);
            p.triangle_count = b.u32(r + patch_triangle_count);
            if (p.vertex_count > vs->count - first_vertex)
                return Error{r + patch_vertex_count,
                             name + "vertices " + str(first_vertex) + " + " + str(p.vertex_count) +
                                 " run past the " + str(vs->count) + " there are"};
            if (p.triangle_count > ts->count - first_triangle)
                return Error{r + patch_triangle_count, name + "triangles " + str(first_triangle) +
                                                           " + " + str(p.triangle_count) +
                                                           " run past the " + str(ts->count) +
                                                           " there are"};
            p.first_vertex = uint32_t(first_vertex);
            p.first_triangle = uint32_t(first_triangle);
            first_vertex += p.vertex_count;
            first_triangle += p.triangle_count;
        }
        if (first_vertex != vs->count)
            return Error{table_count(vs), "the trim patches hold " + str(first_vertex) +
                                              " vertices, the trim vertices section " +
                                              str(vs->count)};
        if (first_triangle != ts->count)
            return Error{table_count(ts), "the trim patches hold " + str(first_triangle) +
                                              " triangles, the trim triangles section " +
                                              str(ts->count)};
        t.vertices.resize(vs->count);
        for (uint64_t k = 0; k < vs->count; ++k) {
            const uint64_t r = vs->offset + k * trim_vertex_bytes;
            trim::Vertex& v = t.vertices[k];
            for (int d = 0; d < 2; ++d) v.uv[d] = b.f64(r + vertex_uv + 8 * uint64_t(d));
            v.curve_vertex = b.u32(r + vertex_curve);
        }
        t.triangles.resize(ts->count);
        for (uint64_t k = 0; k < ts->count; ++k) {
            const uint64_t r = ts->offset + k * trim_triangle_bytes;
            trim::Triangle& tri = t.triangles[k];
            for (int c = 0; c < 3; ++c) tri.v[c] = b.u32(r + triangle_v + 4 * uint64_t(c));
            tri.span = b.u32(r + triangle_span);
            const uint64_t flags = b.get(r + triangle_flags, 1);
            constexpr uint64_t known = triangle_forward | triangle_side | triangle_flip;
            if (flags & ~known)
                return Error{r + triangle_flags,
                             "trim triangle " + str(k) + ": unknown flags " + str(flags & ~known)};
            tri.forward = flags & triangle_forward;
            tri.side = (flags & triangle_side) ? 1 : 0;
            tri.flip = flags & triangle_flip;
        }
        t.curve_vertices.resize(cvs->count);
        for (uint64_t k = 0; k < cvs->count; ++k) {
            const uint64_t r = cvs->offset + k * curve_vertex_bytes;
            trim::CurveVertex& c = t.curve_vertices[k];
            c.region = b.u32(r + cv_region);
            c.t = b.f64(r + cv_t);
            for (int d = 0; d < 4; ++d) c.u[d] = b.f64(r + cv_u + 8 * uint64_t(d));
            for (int d = 0; d < 3; ++d) c.p[d] = b.f64(r + cv_p + 8 * uint64_t(d));
        }
        t.spans.resize(ss->count);
        for (uint64_t k = 0; k < ss->count; ++k) {
            const uint64_t r = ss->offset + k * curve_span_bytes;
            trim::Span& sp = t.spans[k];
            sp.region = b.u32(r + span_region);
            sp.t0 = b.f64(r + span_t0);
            sp.t1 = b.f64(r + span_t1);
            sp.v0 = b.u32(r + span_v0);
            sp.v1 = b.u32(r + span_v1);
        }
    }
    // Its length (at most the file's size) is checked with the other
    // invariants below.
    if (const SectionInfo* s = section(SectionKind::object_name))
        if (const uint8_t* p = b.at(s->offset, s->count))
            obj.object_name.assign(reinterpret_cast<const char*>(p), s->count);
    if (b.overrun) return Error{0, "internal error: the reader read outside the file"};

    if (std::optional<Flaw> flaw = find_flaw(obj))
        return Error{flaw_offset(*flaw, loaded.sections), flaw->message};
    return loaded;
}

} // namespace

Result<Loaded> read(std::span<const uint8_t> bytes) {
    // Nothing here throws for bad input; this catches what could still come
    // from the library (allocation), so that no exception leaves the reader.
    try {
        return read_checked(bytes);
    } catch (const std::bad_alloc&) {
        return Error{0, "out of memory while reading the object"};
    } catch (const std::exception& e) {
        return Error{0, std::string("internal error: ") + e.what()};
    }
}

Result<Loaded> read_file(const std::string& path) {
    constexpr uint64_t max_file = uint64_t(64) << 20;
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f) return Error{0, path + ": cannot open"};
    const std::streamoff end = f.tellg();
    if (end < 0) return Error{0, path + ": cannot read its size"};
    if (uint64_t(end) > max_file)
        return Error{0,
                     path + ": " + str(uint64_t(end)) + " bytes, larger than any .shobj (64 MiB)"};
    std::vector<uint8_t> bytes(static_cast<size_t>(end));
    f.seekg(0);
    if (!f.read(reinterpret_cast<char*>(bytes.data()), end))
        return Error{0, path + ": cannot read"};
    Result<Loaded> r = read(bytes);
    if (!r) return Error{r.error().offset, path + ": " + r.error().message};
    return r;
}

} // namespace shapes::shobj
