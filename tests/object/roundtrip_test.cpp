// .shobj round trips, the byte layout, the writer's refusals, the identity
// check and the footprint report.
#include <bit>
#include <cstdlib>
#include <filesystem>
#include <gtest/gtest.h>
#include <unistd.h>

#include "sample.hpp"

namespace shapes::shobj::test {
namespace {

std::vector<uint8_t> sample_bytes() {
    Result<std::vector<uint8_t>> w = write(sample_object());
    EXPECT_TRUE(w) << w.error().to_string();
    return *w;
}

TEST(ShobjRoundTrip, SampleReadsBackIdentical) {
    const Object o = sample_object();
    const std::vector<uint8_t> bytes = sample_bytes();
    Result<Loaded> r = read(bytes);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o));
    // 2.0 without start slopes (the sample has none), 2.1 with them.
    EXPECT_EQ(r->minor, 0);
    EXPECT_EQ(r->file_size, bytes.size());
    // And back again: the encoding is canonical.
    Result<std::vector<uint8_t>> again = write(r->object);
    ASSERT_TRUE(again);
    EXPECT_EQ(*again, bytes);
    EXPECT_FALSE(validate(o));
}

TEST(ShobjRoundTrip, EmptyObject) {
    Object o;
    o.identity = {1, 0, "m"};
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_TRUE(w) << w.error().to_string();
    EXPECT_EQ(w->size(), 32u + 12 * 32 + 13 + 32); // and ten empty sections
    Result<Loaded> r = read(*w);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o));
}

TEST(ShobjRoundTrip, SpecialDoublesSurviveBitExactly) {
    Object o = sample_object();
    o.curves.origin = {-0.0, 5e-324, 1.7976931348623157e308};
    o.spline = {-0.0, 4.9406564584124654e-324, -1e300};
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_TRUE(w);
    Result<Loaded> r = read(*w);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o));
}

TEST(ShobjLayout, HeaderAndTableBytes) {
    const std::vector<uint8_t> f = sample_bytes();
    ASSERT_EQ(f.size(), 767u);
    EXPECT_EQ(std::string(f.begin(), f.begin() + 6), std::string("SHOBJ\0", 6));
    EXPECT_EQ(peek(f, 6, 2), 2u);    // major
    EXPECT_EQ(peek(f, 16, 2), 0u);   // minor
    EXPECT_EQ(peek(f, 18, 2), 0u);   // flags
    EXPECT_EQ(peek(f, 20, 4), 12u);  // sections
    EXPECT_EQ(peek(f, 24, 8), 767u); // total size
    EXPECT_EQ(peek(f, 8, 8), crc64({f.data() + 16, f.size() - 16}));
    // kind, flags, offset, size, count of each section, in kind order; only
    // the object name is optional (flags 0).
    const uint64_t expect[12][5] = {{1, 1, 416, 24, 12}, {2, 1, 440, 32, 1},   {3, 1, 472, 24, 3},
                                    {4, 1, 496, 16, 4},  {5, 1, 512, 84, 7},   {6, 1, 596, 32, 4},
                                    {8, 1, 628, 0, 0},   {9, 0, 628, 5, 5},    {10, 1, 633, 2, 2},
                                    {11, 1, 635, 84, 3}, {12, 1, 719, 40, 10}, {13, 1, 759, 8, 1}};
    for (int i = 0; i < 12; ++i) {
        const uint64_t e = 32 + 32 * i;
        EXPECT_EQ(peek(f, e, 4), expect[i][0]) << i;
        EXPECT_EQ(peek(f, e + 4, 4), expect[i][1]) << i;
        EXPECT_EQ(peek(f, e + 8, 8), expect[i][2]) << i;
        EXPECT_EQ(peek(f, e + 16, 8), expect[i][3]) << i;
        EXPECT_EQ(peek(f, e + 24, 8), expect[i][4]) << i;
    }
    const std::vector<SectionInfo> l = layout(sample_object());
    ASSERT_EQ(l.size(), 12u);
    for (int i = 0; i < 12; ++i) EXPECT_EQ(l[i].offset, expect[i][2]);
}

TEST(ShobjLayout, LittleEndianValues) {
    const std::vector<uint8_t> f = sample_bytes();
    // identity: code hash 0x0123456789abcdef, low byte first
    const uint8_t hash[8] = {0xef, 0xcd, 0xab, 0x89, 0x67, 0x45, 0x23, 0x01};
    for (int i = 0; i < 8; ++i) EXPECT_EQ(f[416 + i], hash[i]);
    EXPECT_EQ(std::string(f.begin() + 428, f.begin() + 440), "sample_model");
    // frame: scale 2.5 = 0x4004000000000000
    const uint8_t scale[8] = {0, 0, 0, 0, 0, 0, 0x04, 0x40};
    for (int i = 0; i < 8; ++i) EXPECT_EQ(f[440 + i], scale[i]);
    // curves: pair, then closed | next follows << 1 | closes run << 2 |
    // region count << 3: curve 0 closed with 2 regions, curve 1 with 1 and
    // its next the following curve, curve 2 with 1
    const uint64_t curves[6] = {0, 1 | 2 << 3, 2, 2 | 1 << 3, 1, 1 << 3};
    for (int i = 0; i < 6; ++i) EXPECT_EQ(peek(f, 472 + 4 * i, 4), curves[i]) << i;
    // regions: var | convergence region count << 2
    const uint64_t regions[4] = {0 | 2 << 2, 2 | 1 << 2, 3 | 3 << 2, 1 | 1 << 2};
    for (int i = 0; i < 4; ++i) EXPECT_EQ(peek(f, 496 + 4 * i, 4), regions[i]) << i;
    // convergence regions 0-2 are wide: three zero floats; 3 starts at
    // (1, 2, 3) in binary32 (1.0f = 0x3f800000)
    for (int i = 0; i < 36; ++i) EXPECT_EQ(f[512 + i], 0) << i;
    EXPECT_EQ(peek(f, 548, 4), 0x3f800000u);
    EXPECT_EQ(peek(f, 552, 4), 0x40000000u);
    EXPECT_EQ(peek(f, 556, 4), 0x40400000u);
    EXPECT_EQ(std::string(f.begin() + 628, f.begin() + 633), "wheel");
    // value kinds: of the 11 bounds only bound 3 (region 1's lo) is wide
    EXPECT_EQ(f[633], 0x08);
    EXPECT_EQ(f[634], 0x00);
    // wide starts: 0 (0.1, 0.2, 0.3), 1, 2 (-0.1, 0, 0.1)
    EXPECT_EQ(peek(f, 635, 4), 0u);
    EXPECT_EQ(peek(f, 639, 8), std::bit_cast<uint64_t>(0.1));
    EXPECT_EQ(peek(f, 655, 8), std::bit_cast<uint64_t>(0.3));
    EXPECT_EQ(peek(f, 663, 4), 1u);
    EXPECT_EQ(peek(f, 691, 4), 2u);
    EXPECT_EQ(peek(f, 695, 8), std::bit_cast<uint64_t>(-0.1));
    EXPECT_EQ(peek(f, 711, 8), std::bit_cast<uint64_t>(0.1));
    // narrow values: 0, 0.5, 1 | 1 | 0.25, 0.375, 0.5, 0.75 | 0, 2
    const float narrow[10] = {0, 0.5f, 1, 1, 0.25f, 0.375f, 0.5f, 0.75f, 0, 2};
    for (int i = 0; i < 10; ++i)
        EXPECT_EQ(peek(f, 719 + 4 * i, 4), std::bit_cast<uint32_t>(narrow[i])) << i;
    // wide values: -1.1
    EXPECT_EQ(peek(f, 759, 8), std::bit_cast<uint64_t>(-1.1));
}

TEST(ShobjLayout, LinksAsBitsWherePossible) {
    // Pieces 1 -> 2 -> 3 -> 1 (a loop) and 4 -> 0: the first two links are
    // the "next follows" bit, the loop's last the "closes run" bit, and only
    // 4 -> 0 needs a record.
    Object o = sample_object();
    curve::CurveSet& cs = o.curves;
    // One region per curve: the sample's four and a fifth.
    cs.curves = {{0, 0, 1, false, 4, curve::no_curve},
                 {1, 1, 1, false, 3, 2},
                 {2, 2, 1, false, 1, 3},
                 {1, 3, 1, false, 2, 1},
                 {2, 4, 1, false, curve::no_curve, 0}};
    cs.regions.push_back({0, 0.0, 1.0, 7, 1});
    cs.conv.push_back({0.0, 1.0, {1.0, 1.0, 1.0}});
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_TRUE(w) << w.error().to_string();
    Result<Loaded> r = read(*w);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o));
    const std::vector<SectionInfo>& t = r->sections;
    ASSERT_EQ(t[6].kind, uint32_t(SectionKind::curve_links));
    ASSERT_EQ(t[6].count, 1u);
    EXPECT_EQ(peek(*w, t[6].offset, 4), 4u);
    EXPECT_EQ(peek(*w, t[6].offset + 4, 4), 0u);
    const uint64_t words = t[2].offset + 4;
    EXPECT_EQ(peek(*w, words + 8 * 1, 4) & 7, 2u); // 1 -> 2: next follows
    EXPECT_EQ(peek(*w, words + 8 * 2, 4) & 7, 2u); // 2 -> 3
    EXPECT_EQ(peek(*w, words + 8 * 3, 4) & 7, 4u); // 3 -> 1: closes the run 1..3
    EXPECT_EQ(peek(*w, words + 8 * 4, 4) & 7, 0u); // 4 -> 0: the record
    const std::string info = info_report(*r);
    EXPECT_NE(info.find("linked pieces: 5, in 1 open chains and 1 closed loops"), std::string::npos)
        << info;
}

TEST(ShobjLayout, StartPointsNarrowOnlyWhereExact) {
    // A start exact in binary32 is stored in 12 bytes, any other in 12 + 28;
    // both read back bit for bit (0.1f widened is exact; 0.1 is not).
    Object o = sample_object();
    for (curve::ConvergenceRegion& v : o.curves.conv)
        v.start = {double(0.1f), -0.0, double(1e-40f)};
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_TRUE(w) << w.error().to_string();
    EXPECT_EQ(w->size(), 767u - 3 * 28);
    Result<Loaded> r = read(*w);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o));
    o.curves.conv[5].start[2] = 1e-50; // below binary32's subnormals
    o.curves.conv[6].start[0] = 1e39;  // above its largest
    w = write(o);
    ASSERT_TRUE(w);
    EXPECT_EQ(w->size(), 767u - 1 * 28);
    r = read(*w);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o));
}

TEST(ShobjLayout, StartSlopesOnlyWhereThereAreSome) {
    // Regions 1 and 5 with slopes: a start slopes section of two 16-byte
    // entries and its 32-byte table entry, stamped 2.1; read back bit for
    // bit and written again the same. Without slopes the file is the 2.0
    // one, byte for byte.
    Object o = sample_object();
    o.curves.conv[1].slope = {0.5, -0.0, double(0.1f)};
    o.curves.conv[5].slope = {0.0, 1.0, 0.0};
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_TRUE(w) << w.error().to_string();
    EXPECT_EQ(w->size(), 767u + 32 + 2 * 16);
    Result<Loaded> r = read(*w);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o));
    EXPECT_EQ(r->minor, 1);
    Result<std::vector<uint8_t>> again = write(r->object);
    ASSERT_TRUE(again);
    EXPECT_EQ(*again, *w);
    const std::vector<uint8_t> start = *w;
    // The entries: index 1 then 5, three floats each, after the wide values.
    const uint64_t at = 767 + 32;
    EXPECT_EQ(peek(start, at, 4), 1u);
    EXPECT_EQ(peek(start, at + 16, 4), 5u);
    EXPECT_EQ(peek(start, 16, 2), 1u); // the minor version
    // Refused: an index out of order, a zero slope, a slope not finite.
    auto refused = [&](std::vector<uint8_t> f, const std::string& what) {
        fix_checksum(f);
        Result<Loaded> x = read(f);
        ASSERT_FALSE(x) << what;
        EXPECT_NE(x.error().message.find(what), std::string::npos) << x.error().to_string();
    };
    {
        std::vector<uint8_t> f = start;
        poke(f, at + 16, 1, 4);
        refused(f, "not after the entry before it");
    }
    {
        std::vector<uint8_t> f = start;
        poke(f, at + 16, 7, 4);
        refused(f, "but there are 7");
    }
    {
        std::vector<uint8_t> f = start;
        for (int d = 0; d < 3; ++d) poke(f, at + 16 + 4 + 4 * d, 0, 4);
        refused(f, "slope is 0");
    }
    {
        std::vector<uint8_t> f = start;
        poke(f, at + 4, 0x7fc00000u, 4); // a quiet NaN
        refused(f, "slope[0] is nan");
    }
    // The writer refuses a slope not exact in binary32.
    o.curves.conv[5].slope[0] = 0.1;
    Result<std::vector<uint8_t>> bad = write(o);
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("slope[0] is 0.1"), std::string::npos)
        << bad.error().to_string();
    // No slopes: the 2.0 file.
    o = sample_object();
    w = write(o);
    ASSERT_TRUE(w);
    EXPECT_EQ(w->size(), 767u);
    EXPECT_EQ(peek(*w, 16, 2), 0u);
}

TEST(ShobjCompatibility, Format1FilesRefused) {
    // Files the format 1.0 and 1.1 writers wrote (fuzz seeds committed then):
    // refused by their major version, with what to do.
    for (const char* name : {"/sample.shobj", "/sample_1_1.shobj", "/empty.shobj"}) {
        Result<Loaded> r = read_file(std::string(SHAPES_SHOBJ_CORPUS_DIR) + name);
        ASSERT_FALSE(r) << name;
        EXPECT_EQ(r.error().offset, 6u) << name;
        EXPECT_NE(r.error().message.find("made by an older shapes (format 1, this reader reads "
                                         "format 2): bake the model again"),
                  std::string::npos)
            << r.error().to_string();
    }
}

TEST(ShobjCompatibility, Format2SeedsAreTheWritersOutput) {
    // The fuzz seeds of format 2 are the writer's output for the sample, for
    // an empty object and for the trimmed sample (2.2); `cmake --build build
    // --target update-shobj-seeds` writes them again (SHAPES_UPDATE_SEEDS=1).
    Object empty;
    empty.identity = {1, 0, "m"};
    const std::pair<const char*, Object> seeds[] = {{"/sample_2_0.shobj", sample_object()},
                                                    {"/empty_2_0.shobj", empty},
                                                    {"/trimmed_2_2.shobj", trimmed_object()}};
    for (const auto& [name, object] : seeds) {
        const std::string path = std::string(SHAPES_SHOBJ_CORPUS_DIR) + name;
        if (std::getenv("SHAPES_UPDATE_SEEDS")) {
            ASSERT_FALSE(write_file(path, object));
        }
        Result<Loaded> r = read_file(path);
        ASSERT_TRUE(r) << r.error().to_string();
        EXPECT_TRUE(same(r->object, object)) << name;
        EXPECT_EQ(r->file_size, write(object)->size()) << name;
    }
}

TEST(ShobjChecksum, Crc64CheckValue) {
    const std::string s = "123456789";
    EXPECT_EQ(code_hash(s), 0x995dc9bbdf1939faull);
    // Incremental use gives the same as one pass.
    const auto* p = reinterpret_cast<const uint8_t*>(s.data());
    EXPECT_EQ(crc64({p + 4, 5}, crc64({p, 4})), 0x995dc9bbdf1939faull);
    EXPECT_EQ(crc64({}), 0u);
}

TEST(ShobjWriter, RefusesInvalidObjectWithTheOffsetItWouldHave) {
    Object o = sample_object();
    o.curves.regions[2].lo = 1.5; // > hi 0.75
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_FALSE(w);
    EXPECT_EQ(w.error().offset, 719u + 4 * 4); // narrow value 4 (bound 5)
    EXPECT_NE(w.error().message.find("parameterization region 2"), std::string::npos);
    ASSERT_TRUE(validate(o));
    EXPECT_EQ(validate(o)->offset, 719u + 4 * 4);

    o = sample_object();
    o.curves.conv[4].lo = 0.4; // gap after conv 3, which ends at 0.375
    ASSERT_FALSE(write(o));
    EXPECT_NE(write(o).error().message.find("tile"), std::string::npos);
    // conv 4's lo is bound 6, the second wide value once 0.4 is one.
    EXPECT_EQ(write(o).error().offset, 719u + 9 * 4 + 8);

    // A shared bound is stored once: -0 against +0 is a mismatch.
    o = sample_object();
    o.curves.conv[0].lo = -0.0;
    ASSERT_FALSE(write(o));
    EXPECT_NE(write(o).error().message.find("convergence region 0: starts at -0, but must start "
                                            "at 0"),
              std::string::npos)
        << write(o).error().to_string();
    o = sample_object();
    o.curves.regions[3].lo = -0.0; // its convergence region starts at +0
    ASSERT_FALSE(write(o));
    o.curves.conv[6].lo = -0.0; // both -0: stored once, read back as -0
    Result<std::vector<uint8_t>> w0 = write(o);
    ASSERT_TRUE(w0) << w0.error().to_string();
    Result<Loaded> r0 = read(*w0);
    ASSERT_TRUE(r0) << r0.error().to_string();
    EXPECT_TRUE(same(r0->object, o));

    // The format stores counts, not ranges: the regions must be in order.
    o = sample_object();
    std::swap(o.curves.curves[1], o.curves.curves[2]);
    o.curves.curves[1].next = 1;
    o.curves.curves[2].prev = 2;
    ASSERT_FALSE(write(o));
    EXPECT_NE(write(o).error().message.find("curve 1: its regions start at 3, but must start at 2"),
              std::string::npos)
        << write(o).error().to_string();
    EXPECT_EQ(write(o).error().offset, 484u);
    o = sample_object();
    o.curves.regions[3].first_conv = 5;
    ASSERT_FALSE(write(o));
    EXPECT_NE(write(o).error().message.find("must start at 6"), std::string::npos);

    o = sample_object();
    o.identity.module = "";
    ASSERT_FALSE(write(o));
    o.identity.module = std::string(256, 'a');
    ASSERT_FALSE(write(o));
    o.identity.module = "has space";
    ASSERT_FALSE(write(o));
    o.identity.module = std::string(255, 'a');
    EXPECT_TRUE(write(o));
}

TEST(ShobjIdentity, PlayerRefusesAnotherModelsObject) {
    const Object o = sample_object();
    EXPECT_FALSE(check_identity(o, o.identity));
    Identity other = o.identity;
    other.code_hash ^= 1;
    std::optional<std::string> m = check_identity(o, other);
    ASSERT_TRUE(m);
    EXPECT_NE(m->find("sample_model"), std::string::npos);
    EXPECT_NE(m->find("bake the object again"), std::string::npos);
    other = o.identity;
    other.module = "another";
    EXPECT_TRUE(check_identity(o, other));
    other = o.identity;
    other.pair_count = 4;
    EXPECT_TRUE(check_identity(o, other));
}

TEST(ShobjFile, WriteFileReadFile) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("shobj_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "sample.shobj").string();
    ASSERT_FALSE(write_file(path, sample_object()));
    Result<Loaded> r = read_file(path);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, sample_object()));
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

    Result<Loaded> missing = read_file((dir / "missing.shobj").string());
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("missing.shobj: cannot open"), std::string::npos);

    Object bad = sample_object();
    bad.curves.scale = 0;
    std::optional<Error> e = write_file((dir / "bad.shobj").string(), bad);
    ASSERT_TRUE(e);
    EXPECT_NE(e->message.find("bad.shobj: not written: scale"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(dir / "bad.shobj"));
    std::filesystem::remove_all(dir);
}

TEST(ShobjFootprint, SectionsAddUpToTheFile) {
    const std::vector<uint8_t> f = sample_bytes();
    Result<Loaded> r = read(f);
    ASSERT_TRUE(r);
    const Footprint fp = footprint(r->sections);
    ASSERT_EQ(fp.sections.size(), 12u);
    EXPECT_EQ(fp.sections[4].name, "conv regions");
    EXPECT_EQ(fp.sections[4].count, 7u);
    EXPECT_EQ(fp.sections[4].bytes, 84u);
    EXPECT_EQ(fp.sections[6].name, "curve links");
    EXPECT_EQ(fp.sections[6].bytes, 0u);
    EXPECT_EQ(fp.sections[8].name, "value kinds");
    EXPECT_EQ(fp.sections[8].bytes, 2u);
    EXPECT_EQ(fp.sections[9].name, "wide starts");
    EXPECT_EQ(fp.sections[9].count, 3u);
    EXPECT_EQ(fp.sections[9].bytes, 84u);
    EXPECT_EQ(fp.sections[10].name, "narrow values");
    EXPECT_EQ(fp.sections[10].bytes, 40u);
    EXPECT_EQ(fp.sections[11].name, "wide values");
    EXPECT_EQ(fp.sections[11].bytes, 8u);
    EXPECT_EQ(fp.sections[7].name, "object name");
    EXPECT_EQ(fp.sections[7].bytes, 5u);
    EXPECT_EQ(fp.overhead, 416u);
    EXPECT_EQ(fp.data, 351u);
    EXPECT_EQ(fp.total, f.size());
    // The writer's layout accounts for the same bytes without writing.
    EXPECT_EQ(footprint(layout(sample_object())).total, f.size());

    const RegionStats st = region_stats(r->object.curves);
    EXPECT_EQ(st.param_regions_per_curve, (std::vector<uint32_t>{2, 1, 1}));
    EXPECT_EQ(st.conv_regions_per_param_region, (std::vector<uint32_t>{2, 1, 3, 1}));

    const std::string info = info_report(*r);
    for (const char* s :
         {"object wheel\n", "module sample_model", "0x0123456789abcdef", "3 CSG pairs",
          "format 2.0, 767 bytes", "conv regions", "curve links", "object name", "header and table",
          "total", "curves: 3 (1 closed)", "linked pieces: 2, in 1 open chains and 0 closed loops",
          "mean 1.33", "mean 1.75"})
        EXPECT_NE(info.find(s), std::string::npos) << s << "\n" << info;
}

TEST(ShobjFootprint, LinkedLoopsCounted) {
    // Curves 1 and 2 joined both ways: one closed loop of two pieces.
    Object o = sample_object();
    o.curves.curves[1].prev = 2;
    o.curves.curves[2].next = 1;
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_TRUE(w) << w.error().to_string();
    Result<Loaded> r = read(*w);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, o));
    const std::string info = info_report(*r);
    EXPECT_NE(info.find("linked pieces: 2, in 0 open chains and 1 closed loops"), std::string::npos)
        << info;
}

} // namespace
} // namespace shapes::shobj::test
