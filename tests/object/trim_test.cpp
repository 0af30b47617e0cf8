// The trimmed patch domains in the .shobj (format 2.2): round trips bit for
// bit, the byte layout of the five trim sections, the minor version they
// stamp, a file without them exactly as before, and the refusal of every
// invariant violation -- by write() for an object in memory, and by read()
// for a file corrupted by hand (checksum recomputed, so that the structural
// validation is what refuses it).
#include <bit>
#include <cstdio>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <iterator>
#include <limits>

#include "allocation_probe.hpp"
#include "sample.hpp"

namespace shapes::shobj::test {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

std::vector<uint8_t> trimmed_bytes() {
    Result<std::vector<uint8_t>> w = write(trimmed_object());
    EXPECT_TRUE(w) << w.error().to_string();
    return *w;
}

// Offsets in the trimmed sample (TrimLayout checks them): 17 sections, the
// trim patches after the spline (kind 7), the other four at the end.
constexpr uint64_t tp_at = 788, tv_at = 1011, tt_at = 1211, cv_at = 1313, sp_at = 1585,
                   trimmed_size = 1641;
constexpr int tp_entry = 6, name_entry = 8, tv_entry = 13, tt_entry = 14;
constexpr uint64_t entry(int i) {
    return 32 + 32 * uint64_t(i);
}
// Records: patch i, vertex k, triangle k, curve vertex k, span k.
constexpr uint64_t patch(uint64_t i) {
    return tp_at + 14 * i;
}
constexpr uint64_t vertex(uint64_t k) {
    return tv_at + 20 * k;
}
constexpr uint64_t triangle(uint64_t k) {
    return tt_at + 17 * k;
}
constexpr uint64_t curve_vertex(uint64_t k) {
    return cv_at + 68 * k;
}
constexpr uint64_t span(uint64_t k) {
    return sp_at + 28 * k;
}

void expect_refused(const std::vector<uint8_t>& f, const std::string& what, uint64_t offset) {
    Result<Loaded> r = read(f);
    ASSERT_FALSE(r) << "accepted; expected: " << what;
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().to_string();
    EXPECT_EQ(r.error().offset, offset) << r.error().to_string();
}

std::vector<uint8_t> file_bytes(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(TrimRoundTrip, TrimmedSampleReadsBackIdentical) {
    const Object o = trimmed_object();
    EXPECT_FALSE(validate(o));
    const std::vector<uint8_t> bytes = trimmed_bytes();
    ASSERT_EQ(bytes.size(), trimmed_size);
    Result<Loaded> r = read(bytes);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o)); // every field, doubles bit for bit, ranges derived
    EXPECT_EQ(r->minor, 2);
    Result<std::vector<uint8_t>> again = write(r->object);
    ASSERT_TRUE(again);
    EXPECT_EQ(*again, bytes);
    // The seam-doubled vertices of patch 2 share curve vertex 0 (and so its
    // point); patch 6's vertex 5 is the same curve vertex from the b side.
    const trim::TrimSet& t = r->object.trim;
    EXPECT_EQ(t.vertices[1].curve_vertex, 0u);
    EXPECT_EQ(t.vertices[4].curve_vertex, 0u);
    EXPECT_EQ(t.vertices[5].curve_vertex, 0u);
    EXPECT_EQ(t.patches[4].first_vertex, 5u);
    EXPECT_EQ(t.patches[4].first_triangle, 3u);
    EXPECT_EQ(t.patches[5].first_vertex, 10u);
    EXPECT_EQ(std::bit_cast<uint64_t>(t.curve_vertices[1].u[3]), 0x8000000000000000ull); // -0
}

TEST(TrimRoundTrip, WholeAndDroppedOnly) {
    // Patches without triangles: the five sections, three of them empty.
    Object o = sample_object();
    o.trim.patches = {{0, trim::State::whole, true}, {3, trim::State::dropped, false}};
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_TRUE(w) << w.error().to_string();
    EXPECT_EQ(w->size(), 767u + 5 * 32 + 2 * 14);
    Result<Loaded> r = read(*w);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o));
    EXPECT_EQ(r->minor, 2);
    EXPECT_EQ(r->sections.size(), 17u);
}

TEST(TrimLayout, TableAndRecordBytes) {
    const std::vector<uint8_t> f = trimmed_bytes();
    EXPECT_EQ(peek(f, 16, 2), 2u);  // minor
    EXPECT_EQ(peek(f, 20, 4), 17u); // sections
    EXPECT_EQ(peek(f, 24, 8), trimmed_size);
    // kind, flags, offset, size, count; the trim sections are required.
    const uint64_t expect[17][5] = {
        {1, 1, 576, 24, 12}, {2, 1, 600, 32, 1},     {3, 1, 632, 24, 3},    {4, 1, 656, 16, 4},
        {5, 1, 672, 84, 7},  {6, 1, 756, 32, 4},     {7, 1, 788, 84, 6},    {8, 1, 872, 0, 0},
        {9, 0, 872, 5, 5},   {10, 1, 877, 2, 2},     {11, 1, 879, 84, 3},   {12, 1, 963, 40, 10},
        {13, 1, 1003, 8, 1}, {15, 1, 1011, 200, 10}, {16, 1, 1211, 102, 6}, {17, 1, 1313, 272, 4},
        {18, 1, 1585, 56, 2}};
    for (int i = 0; i < 17; ++i)
        for (int k = 0; k < 5; ++k) {
            const uint64_t at = entry(i) + (k == 0 ? 0 : k == 1 ? 4 : 8 * uint64_t(k - 1));
            EXPECT_EQ(peek(f, at, k < 2 ? 4 : 8), expect[i][k]) << i << " " << k;
        }
    const std::vector<SectionInfo> l = layout(trimmed_object());
    ASSERT_EQ(l.size(), 17u);
    for (int i = 0; i < 17; ++i) EXPECT_EQ(l[i].offset, expect[i][2]) << i;

    // Patch records: u32 patch, u8 state, u8 flip, u32 vertex count, u32
    // triangle count. Patch 5 whole and flipped; patch 6 trimmed, 5 and 3.
    EXPECT_EQ(peek(f, patch(3), 4), 5u);
    EXPECT_EQ(f[patch(3) + 4], 1);
    EXPECT_EQ(f[patch(3) + 5], 1);
    EXPECT_EQ(peek(f, patch(3) + 6, 8), 0u);
    EXPECT_EQ(peek(f, patch(4), 4), 6u);
    EXPECT_EQ(f[patch(4) + 4], 2);
    EXPECT_EQ(f[patch(4) + 5], 0);
    EXPECT_EQ(peek(f, patch(4) + 6, 4), 5u);
    EXPECT_EQ(peek(f, patch(4) + 10, 4), 3u);
    EXPECT_EQ(f[patch(5) + 5], 1); // dropped, its flip bit kept
    // Vertices: f64 uv[2], u32 curve vertex.
    EXPECT_EQ(peek(f, vertex(0) + 16, 4), 0xffffffffu);
    EXPECT_EQ(peek(f, vertex(4), 8), std::bit_cast<uint64_t>(1.25));
    EXPECT_EQ(peek(f, vertex(4) + 8, 8), std::bit_cast<uint64_t>(0.1));
    EXPECT_EQ(peek(f, vertex(4) + 16, 4), 0u);
    EXPECT_EQ(peek(f, vertex(6) + 8, 8), 0x8000000000000000ull);
    // Triangles: u32 v[3], u32 span, u8 forward | side << 1 | flip << 2.
    EXPECT_EQ(peek(f, triangle(0) + 12, 4), 0xffffffffu);
    EXPECT_EQ(f[triangle(0) + 16], 1);
    EXPECT_EQ(peek(f, triangle(2), 4), 3u);
    EXPECT_EQ(peek(f, triangle(2) + 4, 4), 2u);
    EXPECT_EQ(peek(f, triangle(2) + 8, 4), 4u);
    EXPECT_EQ(peek(f, triangle(2) + 12, 4), 0u);
    EXPECT_EQ(f[triangle(2) + 16], 4); // backward, side a, flipped
    EXPECT_EQ(f[triangle(3) + 16], 3); // forward, side b
    EXPECT_EQ(f[triangle(4) + 16], 2); // backward, side b
    EXPECT_EQ(peek(f, triangle(4) + 12, 4), 1u);
    // Curve vertices: u32 region, f64 t, f64 u[4], f64 p[3].
    EXPECT_EQ(peek(f, curve_vertex(1), 4), 0u);
    EXPECT_EQ(peek(f, curve_vertex(1) + 4, 8), std::bit_cast<uint64_t>(0.75));
    EXPECT_EQ(peek(f, curve_vertex(1) + 12 + 24, 8), 0x8000000000000000ull);
    EXPECT_EQ(peek(f, curve_vertex(1) + 44 + 16, 8), std::bit_cast<uint64_t>(1e-300));
    EXPECT_EQ(peek(f, curve_vertex(3) + 44 + 16, 8), std::bit_cast<uint64_t>(-9.1));
    // Spans: u32 region, f64 t0, f64 t1, u32 v0, u32 v1.
    EXPECT_EQ(peek(f, span(1), 4), 2u);
    EXPECT_EQ(peek(f, span(1) + 4, 8), std::bit_cast<uint64_t>(0.5));
    EXPECT_EQ(peek(f, span(1) + 12, 8), std::bit_cast<uint64_t>(0.7));
    EXPECT_EQ(peek(f, span(1) + 20, 4), 2u);
    EXPECT_EQ(peek(f, span(1) + 24, 4), 3u);
}

TEST(TrimLayout, MinorVersionIsTheLowestThatDefinesTheSections) {
    auto minor = [](const Object& o) {
        Result<std::vector<uint8_t>> w = write(o);
        EXPECT_TRUE(w) << w.error().to_string();
        Result<Loaded> r = read(*w);
        EXPECT_TRUE(r) << r.error().to_string();
        EXPECT_EQ(r->minor, peek(*w, 16, 2));
        return peek(*w, 16, 2);
    };
    Object o = sample_object();
    EXPECT_EQ(minor(o), 0u);
    o.curves.conv[1].slope = {0.5, 0.0, 0.0};
    EXPECT_EQ(minor(o), 1u);
    o = trimmed_object();
    EXPECT_EQ(minor(o), 2u);
    o.curves.conv[1].slope = {0.5, 0.0, 0.0};
    EXPECT_EQ(minor(o), 2u);
    EXPECT_EQ(format_minor, 2);
}

TEST(TrimLayout, WithoutTrimTheFormer2_0WritersBytes) {
    // The committed format 2.0 seeds were written before the trim sections
    // existed: an object without trim is still written byte for byte so.
    Object empty;
    empty.identity = {1, 0, "m"};
    const std::pair<const char*, Object> seeds[] = {{"/sample_2_0.shobj", sample_object()},
                                                    {"/empty_2_0.shobj", empty}};
    for (const auto& [name, object] : seeds) {
        const std::vector<uint8_t> committed =
            file_bytes(std::string(SHAPES_SHOBJ_CORPUS_DIR) + name);
        ASSERT_FALSE(committed.empty()) << name;
        Result<std::vector<uint8_t>> w = write(object);
        ASSERT_TRUE(w);
        EXPECT_EQ(*w, committed) << name;
    }
}

TEST(TrimFootprint, SectionsNamedAndCounted) {
    Result<Loaded> r = read(trimmed_bytes());
    ASSERT_TRUE(r) << r.error().to_string();
    const Footprint fp = footprint(r->sections);
    ASSERT_EQ(fp.sections.size(), 17u);
    const std::tuple<int, const char*, uint64_t, uint64_t> expect[] = {
        {6, "trim patches", 6, 84},
        {13, "trim vertices", 10, 200},
        {14, "trim triangles", 6, 102},
        {15, "curve vertices", 4, 272},
        {16, "curve spans", 2, 56}};
    for (const auto& [i, name, count, bytes] : expect) {
        EXPECT_EQ(fp.sections[i].name, name);
        EXPECT_EQ(fp.sections[i].count, count) << name;
        EXPECT_EQ(fp.sections[i].bytes, bytes) << name;
    }
    EXPECT_EQ(fp.overhead, 576u);
    EXPECT_EQ(fp.total, trimmed_size);
    EXPECT_EQ(footprint(layout(trimmed_object())).total, trimmed_size);
    const std::string info = info_report(*r);
    char patches_line[80], spans_line[80];
    std::snprintf(patches_line, sizeof patches_line, "%-24s %10d %10d\n", "trim patches", 6, 84);
    std::snprintf(spans_line, sizeof spans_line, "%-24s %10d %10d\n", "curve spans", 2, 56);
    for (const char* s :
         {"format 2.2, 1641 bytes", (const char*)patches_line, (const char*)spans_line,
          "trim: 6 patches (2 dropped, 2 whole, 2 trimmed), 10 vertices, 6 "
          "triangles (4 curve triangles), 4 curve vertices, 2 spans\n"})
        EXPECT_NE(info.find(s), std::string::npos) << s << "\n" << info;
    Result<Loaded> plain = read(*write(sample_object()));
    ASSERT_TRUE(plain);
    EXPECT_EQ(info_report(*plain).find("trim"), std::string::npos);
}

// --- Every invariant, in memory (write) and in a file (read).

struct Violation {
    std::function<void(trim::TrimSet&)> change;
    std::string message;
    uint64_t offset;
};

TEST(TrimValidation, WriterRefusesEveryViolation) {
    const Violation cases[] = {
        {[](auto& t) { t.patches[2].patch = 1; },
         "trim patch 2: patch 1, not after patch 1 of the trim patch before it", patch(2)},
        {[](auto& t) { t.patches[1].patch = 0; }, "trim patch 1: patch 0, not after patch 0",
         patch(1)},
        {[](auto& t) { t.patches[1].state = trim::State(3); },
         "trim patch 1: state 3 is not 0 (dropped), 1 (whole) or 2 (trimmed)", patch(1) + 4},
        {[](auto& t) { t.patches[3].vertex_count = 1; },
         "trim patch 3: whole, but it has 1 vertices and 0 triangles", patch(3) + 6},
        {[](auto& t) { t.patches[0].triangle_count = 1; },
         "trim patch 0: dropped, but it has 0 vertices and 1 triangles", patch(0) + 10},
        {[](auto& t) { t.patches[2].state = trim::State::whole; },
         "trim patch 2: whole, but it has 5 vertices and 3 triangles", patch(2) + 6},
        {[](auto& t) { t.patches[4].first_vertex = 4; },
         "trim patch 4: its vertices start at 4, but must start at 5", patch(4) + 6},
        {[](auto& t) { t.patches[4].first_triangle = 2; },
         "trim patch 4: its triangles start at 2, but must start at 3", patch(4) + 10},
        {[](auto& t) { t.patches[4].vertex_count = 6; },
         "trim patch 4: vertices 5 + 6 run past the 10 there are", patch(4) + 6},
        {[](auto& t) { t.patches[4].triangle_count = 4; },
         "trim patch 4: triangles 3 + 4 run past the 6 there are", patch(4) + 10},
        {[](auto& t) { t.vertices.push_back({}); }, "trim vertex 10 belongs to no trim patch",
         vertex(10)},
        {[](auto& t) { t.triangles.push_back({}); }, "trim triangle 6 belongs to no trim patch",
         triangle(6)},
        {[](auto& t) { t.triangles[0].v[2] = 5; },
         "trim triangle 0 (of trim patch 2): v[2] is 5, but the patch has 5 vertices",
         triangle(0) + 8},
        {[](auto& t) { t.triangles[5].v[0] = 5; },
         "trim triangle 5 (of trim patch 4): v[0] is 5, but the patch has 5 vertices", triangle(5)},
        {[](auto& t) { t.triangles[3].side = 2; }, "trim triangle 3 (of trim patch 4): side 2",
         triangle(3) + 16},
        {[](auto& t) { t.triangles[1].span = 2; },
         "trim triangle 1 (of trim patch 2): span 2, but there are 2", triangle(1) + 12},
        {[](auto& t) { t.triangles[1].forward = false; },
         "trim triangle 1 (of trim patch 2): v[1] (vertex 1 of the patch) is at curve vertex 0, "
         "but its span 0 (backward) puts it at curve vertex 1",
         triangle(1) + 4},
        {[](auto& t) { t.triangles[4].forward = true; },
         "trim triangle 4 (of trim patch 4): v[1] (vertex 4 of the patch) is at curve vertex 3, "
         "but its span 1 (forward) puts it at curve vertex 2",
         triangle(4) + 4},
        {[](auto& t) { t.vertices[2].curve_vertex = trim::none; },
         "trim triangle 1 (of trim patch 2): v[2] (vertex 2 of the patch) is on no curve vertex, "
         "but its span 0 (forward) puts it at curve vertex 1",
         triangle(1) + 8},
        {[](auto& t) { t.triangles[0].span = 0; }, // a simple triangle made a curve one
         "trim triangle 0 (of trim patch 2): v[1] (vertex 2 of the patch) is at curve vertex 1, "
         "but its span 0 (forward) puts it at curve vertex 0",
         triangle(0) + 4},
        {[](auto& t) { t.vertices[1].curve_vertex = 4; },
         "trim vertex 1: curve vertex 4, but there "
         "are 4",
         vertex(1) + 16},
        {[](auto& t) { t.vertices[7].uv[0] = inf; }, "trim vertex 7: uv[0] is inf", vertex(7)},
        {[](auto& t) { t.vertices[4].uv[1] = nan; }, "trim vertex 4: uv[1] is nan", vertex(4) + 8},
        {[](auto& t) { t.spans[0].region = 4; },
         "curve span 0: parameterization region 4, but there are 4", span(0)},
        {[](auto& t) { t.spans[1].t0 = 0.7; },
         "curve span 1: t0 0.69999999999999996 is not below t1 0.69999999999999996", span(1) + 4},
        {[](auto& t) { t.spans[0].t0 = 0.8; }, "curve span 0: t0 0.80000000000000004 is not below",
         span(0) + 4},
        {[](auto& t) { t.spans[1].t1 = 0.8; },
         "curve span 1: t1 0.80000000000000004 is outside parameterization region 2's [0.25, "
         "0.75]",
         span(1) + 12},
        {[](auto& t) { t.spans[0].t0 = -0.125; },
         "curve span 0: t0 -0.125 is outside parameterization region 0's [0, 1]", span(0) + 4},
        {[](auto& t) { t.spans[0].v1 = 4; }, "curve span 0: v1 is curve vertex 4, but there are 4",
         span(0) + 24},
        {[](auto& t) { t.spans[1].v0 = 9; }, "curve span 1: v0 is curve vertex 9", span(1) + 20},
        {[](auto& t) { t.spans[0].t1 = nan; }, "curve span 0: t1 is nan", span(0) + 12},
        {[](auto& t) { t.curve_vertices[3].region = 4; },
         "curve vertex 3: parameterization region 4, but there are 4", curve_vertex(3)},
        {[](auto& t) { t.curve_vertices[2].t = inf; }, "curve vertex 2: t is inf",
         curve_vertex(2) + 4},
        {[](auto& t) { t.curve_vertices[0].u[3] = -inf; }, "curve vertex 0: u[3] is -inf",
         curve_vertex(0) + 12 + 24},
        {[](auto& t) { t.curve_vertices[1].p[2] = nan; }, "curve vertex 1: p[2] is nan",
         curve_vertex(1) + 44 + 16},
    };
    for (const Violation& v : cases) {
        Object o = trimmed_object();
        v.change(o.trim);
        Result<std::vector<uint8_t>> w = write(o);
        ASSERT_FALSE(w) << "written; expected: " << v.message;
        EXPECT_NE(w.error().message.find("not written: " + v.message), std::string::npos)
            << w.error().to_string();
        EXPECT_EQ(w.error().offset, v.offset) << w.error().to_string();
        ASSERT_TRUE(validate(o));
        EXPECT_EQ(validate(o)->offset, v.offset);
    }
    // Without patches, nothing else: the file would hold no trim sections.
    Object o = trimmed_object();
    o.trim.patches.clear();
    o.trim.vertices.clear();
    o.trim.triangles.clear();
    ASSERT_FALSE(write(o));
    EXPECT_NE(write(o).error().message.find(
                  "4 curve vertices, but no trim patches (an object without trim has none)"),
              std::string::npos)
        << write(o).error().to_string();
    EXPECT_EQ(write(o).error().offset, cv_at - 14 * 6 - 200 - 102);
    o.trim.curve_vertices.clear();
    EXPECT_NE(write(o).error().message.find("2 curve spans, but no trim patches"),
              std::string::npos);
    o.trim.spans.clear();
    EXPECT_TRUE(write(o)); // the sample without trim
}

// A corruption of the trimmed file: bytes poked, checksum recomputed.
struct Corruption {
    std::function<void(std::vector<uint8_t>&)> poke;
    std::string message;
    uint64_t offset;
};

std::function<void(std::vector<uint8_t>&)> u8(uint64_t at, uint8_t v) {
    return [=](auto& f) { f.at(at) = v; };
}
std::function<void(std::vector<uint8_t>&)> u32(uint64_t at, uint32_t v) {
    return [=](auto& f) { poke(f, at, v, 4); };
}
std::function<void(std::vector<uint8_t>&)> f64(uint64_t at, double v) {
    return [=](auto& f) { poke_f64(f, at, v); };
}

TEST(TrimValidation, ReaderRefusesCorruptedFiles) {
    const Corruption cases[] = {
        {u32(patch(2), 1), "trim patch 2: patch 1, not after patch 1", patch(2)},
        {u32(patch(5), 6), "trim patch 5: patch 6, not after patch 6", patch(5)},
        {u8(patch(1) + 4, 3), "trim patch 1: state 3 is not 0 (dropped), 1 (whole) or 2",
         patch(1) + 4},
        {u8(patch(1) + 5, 2), "trim patch 1: flip is 2, not 0 or 1", patch(1) + 5},
        {u8(patch(2) + 4, 0), "trim patch 2: dropped, but it has 5 vertices and 3 triangles",
         patch(2) + 6},
        {[](auto& f) {
             poke(f, patch(0) + 10, 1, 4);
             poke(f, patch(2) + 10, 2, 4);
         },
         "trim patch 0: dropped, but it has 0 vertices and 1 triangles", patch(0) + 10},
        {u32(patch(2) + 6, 4), "the trim patches hold 9 vertices, the trim vertices section 10",
         entry(tv_entry) + 24},
        {u32(patch(2) + 10, 2), "the trim patches hold 5 triangles, the trim triangles section 6",
         entry(tt_entry) + 24},
        {u32(patch(4) + 6, 6), "trim patch 4: vertices 5 + 6 run past the 10 there are",
         patch(4) + 6},
        {u32(patch(4) + 10, 0xffffffff), "trim patch 4: triangles 3 + 4294967295 run past the 6",
         patch(4) + 10},
        {u32(triangle(0) + 8, 5),
         "trim triangle 0 (of trim patch 2): v[2] is 5, but the patch "
         "has 5 vertices",
         triangle(0) + 8},
        {u32(triangle(1) + 12, 2), "trim triangle 1 (of trim patch 2): span 2, but there are 2",
         triangle(1) + 12},
        {u8(triangle(1) + 16, 0),
         "trim triangle 1 (of trim patch 2): v[1] (vertex 1 of the "
         "patch) is at curve vertex 0, but its span 0 (backward)",
         triangle(1) + 4},
        {u32(vertex(2) + 16, trim::none),
         "trim triangle 1 (of trim patch 2): v[2] (vertex 2 of the patch) is on no curve vertex",
         triangle(1) + 8},
        {u32(triangle(4) + 4, 3), // patch 6's vertex 3 is vertex 8, at curve vertex 2
         "trim triangle 4 (of trim patch 4): v[1] (vertex 3 of the patch) is at curve vertex 2, "
         "but its span 1 (backward) puts it at curve vertex 3",
         triangle(4) + 4},
        {u8(triangle(0) + 16, 1 | 8), "trim triangle 0: unknown flags 8", triangle(0) + 16},
        {u8(triangle(5) + 16, 0x80), "trim triangle 5: unknown flags 128", triangle(5) + 16},
        {u32(vertex(1) + 16, 4), "trim vertex 1: curve vertex 4, but there are 4", vertex(1) + 16},
        {f64(vertex(4) + 8, nan), "trim vertex 4: uv[1] is nan", vertex(4) + 8},
        {u32(span(0), 4), "curve span 0: parameterization region 4, but there are 4", span(0)},
        {f64(span(0) + 4, 0.75), "curve span 0: t0 0.75 is not below t1 0.75", span(0) + 4},
        {f64(span(1) + 12, 0.8),
         "curve span 1: t1 0.80000000000000004 is outside "
         "parameterization region 2's [0.25, 0.75]",
         span(1) + 12},
        {f64(span(1) + 4, 0.2), "curve span 1: t0 0.20000000000000001 is outside", span(1) + 4},
        {u32(span(0) + 20, 4), "curve span 0: v0 is curve vertex 4, but there are 4", span(0) + 20},
        {u32(span(1) + 24, 9), "curve span 1: v1 is curve vertex 9, but there are 4", span(1) + 24},
        {f64(span(0) + 12, inf), "curve span 0: t1 is inf", span(0) + 12},
        {u32(curve_vertex(1), 9), "curve vertex 1: parameterization region 9, but there are 4",
         curve_vertex(1)},
        {f64(curve_vertex(0) + 4, nan), "curve vertex 0: t is nan", curve_vertex(0) + 4},
        {f64(curve_vertex(1) + 36, inf), "curve vertex 1: u[3] is inf", curve_vertex(1) + 36},
        {f64(curve_vertex(2) + 52, -inf), "curve vertex 2: p[1] is -inf", curve_vertex(2) + 52},
    };
    for (const Corruption& c : cases) {
        std::vector<uint8_t> f = trimmed_bytes();
        c.poke(f);
        EXPECT_FALSE(read(f)) << c.message; // the checksum
        fix_checksum(f);
        expect_refused(f, c.message, c.offset);
    }
}

TEST(TrimTable, SectionsComeTogether) {
    const std::vector<RawSection> s = split(trimmed_bytes());
    ASSERT_EQ(s.size(), 17u);
    for (int k : {tp_entry, tv_entry, tt_entry, 15, 16}) {
        std::vector<RawSection> t = s;
        const std::string name = section_name(t[k].kind);
        t.erase(t.begin() + k);
        expect_refused(assemble(t, 2, 2),
                       k == tp_entry ? "a trim vertices section, but no trim patches section"
                                     : "trim patches, but no " + name + " section",
                       32);
    }
    // Required, as format 2.2 defines them: a 2.1 reader refuses the file.
    std::vector<RawSection> t = s;
    t[tv_entry].flags = 0;
    expect_refused(assemble(t, 2, 2), "section 13 (trim vertices): flags 0, format 2 defines 1",
                   entry(tv_entry) + 4);
    // No patches but the sections: another encoding of no trim, refused.
    t = s;
    for (int k : {tp_entry, tv_entry, tt_entry, 15, 16}) {
        t[k].payload.clear();
        t[k].count = 0;
    }
    expect_refused(assemble(t, 2, 2), "the trim patches section holds no patches",
                   entry(tp_entry) + 24);
    // In any table order.
    t = s;
    std::swap(t[tp_entry], t[16]);
    std::swap(t[0], t[tv_entry]);
    Result<Loaded> r = read(assemble(t, 2, 2));
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, trimmed_object()));
}

TEST(TrimTable, AllocationAtMostEightTimesTheFile) {
    // A whole patch claiming 100 000 vertices and the 2 MB they need: decoded
    // (24 bytes each) before the patch is refused.
    constexpr uint64_t n = 100000;
    std::vector<RawSection> s = split(trimmed_bytes());
    s[tp_entry].payload.resize(14);
    s[tp_entry].count = 1;
    poke(s[tp_entry].payload, 4, 1, 1);  // whole
    poke(s[tp_entry].payload, 6, n, 4);  // vertex count
    poke(s[tp_entry].payload, 10, 0, 4); // triangle count
    s[tv_entry].payload.assign(20 * n, 0);
    s[tv_entry].count = n;
    s[tt_entry].payload.clear();
    s[tt_entry].count = 0;
    const std::vector<uint8_t> f = assemble(s, 2, 2);
    reset_largest_allocation();
    Result<Loaded> r = read(f);
    const size_t largest = largest_allocation();
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("trim patch 0: whole, but it has 100000 vertices"),
              std::string::npos)
        << r.error().to_string();
    EXPECT_GT(largest, 20 * n);
    EXPECT_LE(largest, 8 * f.size());
}

TEST(TrimCorruption, EveryTruncationAndBitFlip) {
    // Every truncation refused, every flip caught by the checksum; with the
    // checksum recomputed, a flip in the header or table is refused (but the
    // minor version's, and the object name's kind turned into an unknown
    // optional kind), and a flip in the data is refused or read as another
    // object whose canonical encoding is exactly the corrupted file.
    const std::vector<uint8_t> f = trimmed_bytes();
    const Object original = trimmed_object();
    for (size_t n = 0; n < f.size(); ++n) {
        std::vector<uint8_t> t(f.begin(), f.begin() + n);
        ASSERT_FALSE(read(t)) << "accepted a truncation to " << n << " bytes";
        if (n < 32) continue;
        poke(t, 24, n, 8);
        fix_checksum(t);
        Result<Loaded> r = read(t);
        ASSERT_FALSE(r) << "accepted a consistent truncation to " << n << " bytes";
        EXPECT_LE(r.error().offset, n) << r.error().to_string();
    }
    size_t refused = 0, accepted = 0;
    for (size_t i = 0; i < f.size(); ++i)
        for (int bit = 0; bit < 8; ++bit) {
            std::vector<uint8_t> c = f;
            c[i] ^= uint8_t(1u << bit);
            ASSERT_FALSE(read(c)) << "accepted a flip of bit " << bit << " of byte " << i;
            if (i < 16) continue;
            fix_checksum(c);
            Result<Loaded> r = read(c);
            if (!r) {
                ++refused;
                EXPECT_LE(r.error().offset, f.size());
                continue;
            }
            ++accepted;
            if (i == 16 || i == 17) continue; // the minor version
            if (i >= entry(name_entry) && i < entry(name_entry) + 4) {
                ASSERT_FALSE(r->sections[name_entry].known) << "byte " << i << " bit " << bit;
                continue;
            }
            ASSERT_GE(i, 576u) << "accepted a flip of bit " << bit << " of table byte " << i;
            EXPECT_FALSE(same(r->object, original)) << "byte " << i << " bit " << bit << " ignored";
            Result<std::vector<uint8_t>> again = write(r->object);
            ASSERT_TRUE(again) << again.error().to_string();
            EXPECT_EQ(*again, c) << "byte " << i << " bit " << bit;
        }
    EXPECT_GT(refused, 0u);
    EXPECT_GT(accepted, 0u);
}

} // namespace
} // namespace shapes::shobj::test
