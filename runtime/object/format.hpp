// The .shobj byte layout, format 2.2, and the little-endian byte helpers the
// reader and the writer share. All multi-byte values are little-endian;
// doubles are IEEE-754 binary64 and floats binary32 bit patterns.
//
// Header, 32 bytes at offset 0:
//    0   6  magic "SHOBJ\0"
//    6   2  u16 format major version (this code: 2)
//    8   8  u64 CRC-64/XZ of bytes [16, total size)
//   16   2  u16 format minor version
//   18   2  u16 header flags (none defined: must be 0)
//   20   4  u32 section count N
//   24   8  u64 total size of the file in bytes
// The magic and the major version sit before the checksum so that a future
// major version may change everything after them, the checksum included, and
// still be recognised as newer (or, by this reader, a 1.x file as older).
//
// Section table, N entries of 32 bytes at offset 32:
//    0   4  u32 kind (shobj.hpp SectionKind; unknown kinds are skipped)
//    4   4  u32 flags: bit 0 required; the other bits must be 0
//    8   8  u64 offset of the section from the start of the file
//   16   8  u64 size in bytes
//   24   8  u64 element count
// Sections follow the table in table order with no gap between them, and the
// last ends at the total size, so every byte of a file belongs to exactly one
// of header, table or a section. Each known kind appears at most once.
//
// Section contents (count: what the element count counts). Nothing that can
// be derived is stored: a curve's parameterization regions follow the
// previous curve's, and a region's convergence regions the previous
// region's, so only counts are stored, not ranges; convergence regions tile
// their region, so only the points where they meet are stored; a link
// between consecutive pieces is a bit; a value exact in binary32 takes 4
// bytes.
//   identity (1, required)      count = module name length L; size = 12 + L
//      u64 code hash, u32 pair count, L bytes of module name
//   frame (2, required)         count = 1; size = 32
//      f64 scale, f64 origin[3]
//   curves (3, required)        8 bytes per curve
//      u32 pair, u32 word: bit 0 closed, bit 1 next is the following curve,
//      bit 2 next is the first curve of its run (the curves before it joined
//      by bit 1: a closed loop of pieces), bits 3-31 region count
//      (curve i holds the region_count regions after those of curves < i)
//   param regions (4, required) 4 bytes per region
//      u32 var (bits 0-1) | convergence region count << 2
//   conv regions (5, required)  12 bytes per region
//      f32 start[3]: the dependent variables' start values; all twelve bytes
//      0 for a region listed in wide starts
//   spline (6, required, may be absent = empty)  8 bytes per double
//   curve links (8, required)   8 bytes per link
//      u32 curve, u32 next: the links the curve words do not give,
//      ascending by curve (a link sets the curve's next and the next's prev)
//   object name (9, optional; may be absent = empty name)
//                               count = name length L (0..255); size = L
//      L bytes of printable ASCII other than space (0x21-0x7e)
//   value kinds (10, required)  1 byte per 8 bounds
//      The bounds: for each parameterization region in order, its lo, the
//      conv_count - 1 values where its convergence regions meet (ascending:
//      its regions are [lo, s_1], [s_1, s_2], ..., [s_last, hi]), its hi.
//      Bit b (bit b % 8 of byte b / 8): bound b is in wide values (1) or in
//      narrow values (0); the bits past the last bound are 0.
//   wide starts (11, required)  28 bytes per entry
//      u32 convergence region index, f64 start[3], for the start points that
//      are not exact in binary32 (the bake rounds a start to float before it
//      proves it, except on regions so short that every digit may count);
//      indices strictly ascending.
//   narrow values (12, required) 4 bytes per value: f32 bounds, in order
//   wide values (13, required)   8 bytes per value: f64 bounds not exact in
//      binary32, in order
//   start slopes (14, required, may be absent = none; format 2.1)
//                               16 bytes per entry
//      u32 convergence region index, f32 slope[3]: the regions whose Newton
//      start moves with the parameter (curve::start_at: start + slope (c -
//      m), m the region's middle); indices strictly ascending, slopes finite
//      and not all 0. Written only when some region has one, and a file
//      without it is stamped 2.0: a 2.0 reader refuses a file with slopes
//      (a required kind it does not know), since its start points are only
//      proven with them.
// The trimmed patch domains (shapes/trim.hpp; format 2.2), five sections,
// all required: a reader that does not know them would draw a CSG object's
// patches uncut, so a 2.0 or 2.1 reader must refuse the file. They are
// written together, only for an object whose TrimSet is not empty, and a
// file has all five or none; when present, trim patches holds at least one
// record. Vertex and triangle ranges are not stored: a patch's vertices and
// triangles follow the previous patch's, so only counts are. Doubles are
// binary64 bit patterns (finite). A file with them is stamped 2.2.
//   trim patches (7, required, may be absent = no trim)  14 bytes per patch
//      u32 patch (strictly ascending), u8 state (0 dropped, 1 whole, 2
//      trimmed), u8 flip (0 or 1), u32 vertex count, u32 triangle count
//      (both 0 unless trimmed)
//   trim vertices (15, required with trim patches)  20 bytes per vertex
//      f64 uv[2], u32 curve vertex (0xffffffff: none)
//   trim triangles (16, required with trim patches)  17 bytes per triangle
//      u32 v[3] (relative to the patch's first vertex), u32 span
//      (0xffffffff: a simple triangle), u8 flags: bit 0 forward, bit 1 side
//      (0 a, 1 b), bit 2 flip, bits 3-7 0
//   curve vertices (17, required with trim patches)  68 bytes per vertex
//      u32 parameterization region, f64 t, f64 u[4], f64 p[3]
//   curve spans (18, required with trim patches)  28 bytes per span
//      u32 parameterization region, f64 t0, f64 t1, u32 v0, u32 v1
// Every required section but the spline and the trim sections must exist,
// empty or not: a file without one could not be told from one that had lost
// it. (The spline section may be absent for no spline data; the generated
// code embeds its spline data, so it is empty in every file written so far.)
// The writer lays the sections out in kind order; the reader accepts any
// table order.
//
// Format 1 (1.0 and 1.1) stored every range and bound as a u32 or f64, its
// links as two u32 per curve and the start points as f64: 92 bytes per curve
// piece of one region, against 24 + 4 or 8 per bound now. A 1.x file is
// refused with a request to bake it again.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "shapes/shobj.hpp"

namespace shapes::shobj::format {

inline constexpr uint8_t magic[6] = {'S', 'H', 'O', 'B', 'J', 0};

// Header field offsets.
inline constexpr uint64_t at_magic = 0, at_major = 6, at_checksum = 8, at_minor = 16, at_flags = 18,
                          at_section_count = 20, at_total_size = 24;
inline constexpr uint64_t header_size = 32;
inline constexpr uint64_t checksum_from = 16; // the checksum covers [16, total size)

// Section entry field offsets.
inline constexpr uint64_t entry_kind = 0, entry_flags = 4, entry_offset = 8, entry_size = 16,
                          entry_count = 24;
inline constexpr uint64_t entry_size_bytes = 32;

inline constexpr uint64_t identity_fixed = 12; // hash + pair count, before the name
inline constexpr uint64_t module_max = 255;
inline constexpr uint64_t frame_bytes = 32;
inline constexpr uint64_t curve_bytes = 8;
inline constexpr uint64_t param_region_bytes = 4;
inline constexpr uint64_t conv_region_bytes = 12;
inline constexpr uint64_t spline_bytes = 8;
inline constexpr uint64_t link_bytes = 8;
inline constexpr uint64_t name_bytes = 1;
inline constexpr uint64_t kind_bytes = 1;
inline constexpr uint64_t wide_start_bytes = 28;
inline constexpr uint64_t narrow_value_bytes = 4;
inline constexpr uint64_t wide_value_bytes = 8;
inline constexpr uint64_t start_slope_bytes = 16;
inline constexpr uint64_t trim_patch_bytes = 14;
inline constexpr uint64_t trim_vertex_bytes = 20;
inline constexpr uint64_t trim_triangle_bytes = 17;
inline constexpr uint64_t curve_vertex_bytes = 68;
inline constexpr uint64_t curve_span_bytes = 28;
inline constexpr uint64_t object_name_max = 255;

// Field offsets inside records, for error positions. A derived value's
// error points at what it is derived from (a range's start at its count, a
// link at the curve word or the link record).
inline constexpr uint64_t curve_pair = 0, curve_word = 4;
inline constexpr uint64_t region_word = 0;
inline constexpr uint64_t conv_start = 0;
inline constexpr uint64_t link_curve = 0, link_next = 4;
inline constexpr uint64_t wide_index = 0, wide_start = 4;
inline constexpr uint64_t slope_index = 0, slope_value = 4;
inline constexpr uint64_t patch_index = 0, patch_state = 4, patch_flip = 5, patch_vertex_count = 6,
                          patch_triangle_count = 10;
inline constexpr uint64_t vertex_uv = 0, vertex_curve = 16;
inline constexpr uint64_t triangle_v = 0, triangle_span = 12, triangle_flags = 16;
inline constexpr uint64_t cv_region = 0, cv_t = 4, cv_u = 12, cv_p = 44;
inline constexpr uint64_t span_region = 0, span_t0 = 4, span_t1 = 12, span_v0 = 20, span_v1 = 24;
inline constexpr uint8_t triangle_forward = 1, triangle_side = 2, triangle_flip = 4;
inline constexpr uint32_t curve_closed = 1, curve_next_follows = 2, curve_closes_run = 4;
inline constexpr int curve_count_shift = 3, region_count_shift = 2;
// The counts' limits, from the bits the words leave them.
inline constexpr uint64_t max_region_count = (uint64_t(1) << 29) - 1;
inline constexpr uint64_t max_conv_count = (uint64_t(1) << 30) - 1;

// A value is stored in binary32 when it is finite and exact in it.
inline bool narrow(double x) {
    return std::isfinite(x) && std::fabs(x) <= double(std::numeric_limits<float>::max()) &&
           double(static_cast<float>(x)) == x;
}
inline bool narrow(const std::array<double, 3>& s) {
    return narrow(s[0]) && narrow(s[1]) && narrow(s[2]);
}
// The bounds in file order (see value kinds). Bound j + k is convergence
// region k's lo and j + k + 1 its hi, for k in parameterization region j.
std::vector<double> bounds(const curve::CurveSet& cs);
// The curve words' link bits and the links they do not give, from the
// curves' next (prev is implied: the links agree, find_flaw checks).
struct LinkCode {
    std::vector<uint32_t> bits;                        // per curve
    std::vector<std::pair<uint32_t, uint32_t>> others; // (curve, next), by curve
};
LinkCode encode_links(const curve::CurveSet& cs);
// The convergence regions whose start goes to the wide starts section.
std::vector<uint32_t> wide_starts(const curve::CurveSet& cs);
// The convergence regions with a start slope (not all 0).
std::vector<uint32_t> sloped(const curve::CurveSet& cs);
inline bool has_slope(const curve::ConvergenceRegion& r) {
    return r.slope[0] != 0 || r.slope[1] != 0 || r.slope[2] != 0;
}

// What format 2 defines per known kind: its flags and its record size (0 for
// the identity section, whose size is computed from its count), in kind
// order, which is the order the writer lays them out in.
struct KindInfo {
    SectionKind kind;
    const char* name;
    uint32_t flags;
    uint64_t record;
    bool must_exist;
};
inline constexpr KindInfo known_kinds[] = {
    {SectionKind::identity, "identity", section_required, 0, true},
    {SectionKind::frame, "frame", section_required, frame_bytes, true},
    {SectionKind::curves, "curves", section_required, curve_bytes, true},
    {SectionKind::param_regions, "param regions", section_required, param_region_bytes, true},
    {SectionKind::conv_regions, "conv regions", section_required, conv_region_bytes, true},
    {SectionKind::spline, "spline", section_required, spline_bytes, false},
    {SectionKind::trim_patches, "trim patches", section_required, trim_patch_bytes, false},
    {SectionKind::curve_links, "curve links", section_required, link_bytes, true},
    {SectionKind::object_name, "object name", 0, name_bytes, false},
    {SectionKind::value_kinds, "value kinds", section_required, kind_bytes, true},
    {SectionKind::wide_starts, "wide starts", section_required, wide_start_bytes, true},
    {SectionKind::narrow_values, "narrow values", section_required, narrow_value_bytes, true},
    {SectionKind::wide_values, "wide values", section_required, wide_value_bytes, true},
    {SectionKind::start_slopes, "start slopes", section_required, start_slope_bytes, false},
    {SectionKind::trim_vertices, "trim vertices", section_required, trim_vertex_bytes, false},
    {SectionKind::trim_triangles, "trim triangles", section_required, trim_triangle_bytes, false},
    {SectionKind::curve_vertices, "curve vertices", section_required, curve_vertex_bytes, false},
    {SectionKind::curve_spans, "curve spans", section_required, curve_span_bytes, false},
};
// The trim sections, present all together or not at all.
inline constexpr SectionKind trim_kinds[] = {SectionKind::trim_patches, SectionKind::trim_vertices,
                                             SectionKind::trim_triangles,
                                             SectionKind::curve_vertices, SectionKind::curve_spans};
inline bool is_trim_kind(SectionKind kind) {
    for (SectionKind k : trim_kinds)
        if (k == kind) return true;
    return false;
}
const KindInfo* find_kind(uint32_t kind);

// Little-endian loads from a pointer the caller has bounds-checked.
inline uint64_t load(const uint8_t* p, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint64_t(p[i]) << (8 * i);
    return v;
}
inline uint16_t load_u16(const uint8_t* p) {
    return uint16_t(load(p, 2));
}
inline uint32_t load_u32(const uint8_t* p) {
    return uint32_t(load(p, 4));
}
inline uint64_t load_u64(const uint8_t* p) {
    return load(p, 8);
}
inline double load_f64(const uint8_t* p) {
    return std::bit_cast<double>(load(p, 8));
}
inline float load_f32(const uint8_t* p) {
    return std::bit_cast<float>(uint32_t(load(p, 4)));
}

// Appending little-endian stores.
inline void put(std::vector<uint8_t>& out, uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
inline void put_u16(std::vector<uint8_t>& out, uint16_t v) {
    put(out, v, 2);
}
inline void put_u32(std::vector<uint8_t>& out, uint32_t v) {
    put(out, v, 4);
}
inline void put_u64(std::vector<uint8_t>& out, uint64_t v) {
    put(out, v, 8);
}
inline void put_f64(std::vector<uint8_t>& out, double v) {
    put(out, std::bit_cast<uint64_t>(v), 8);
}
inline void put_f32(std::vector<uint8_t>& out, float v) {
    put(out, std::bit_cast<uint32_t>(v), 4);
}
// Overwrites n bytes at offset (the writer's back-patching of the checksum).
inline void poke(std::vector<uint8_t>& out, uint64_t offset, uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out[offset + i] = uint8_t(v >> (8 * i));
}

// The checksum a file's header should hold, from its bytes [16, size).
uint64_t file_checksum(const uint8_t* bytes, uint64_t size);

// Locates an invariant violation found in decoded data: the record of `kind`
// numbered `index`, field at byte `field` of the record (in the sections as
// the writer lays them out: find_flaw maps a derived value to the stored one
// it comes from).
struct Flaw {
    SectionKind kind;
    uint64_t index = 0, field = 0;
    std::string message;
};
// The invariants of an Object (shobj.hpp validate()); nullopt when it holds.
std::optional<Flaw> find_flaw(const Object& object);
// The byte offset of a flaw in a file with this section table.
uint64_t flaw_offset(const Flaw& flaw, const std::vector<SectionInfo>& sections);

} // namespace shapes::shobj::format
