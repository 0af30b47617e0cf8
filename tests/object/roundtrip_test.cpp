// .shobj round trips, the byte layout, the writer's refusals, the identity
// check and the footprint report.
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
    EXPECT_EQ(r->minor, format_minor);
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
    EXPECT_EQ(w->size(), 32u + 8 * 32 + 13 + 32); // empty links and name sections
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
    ASSERT_EQ(f.size(), 845u);
    EXPECT_EQ(std::string(f.begin(), f.begin() + 6), std::string("SHOBJ\0", 6));
    EXPECT_EQ(peek(f, 6, 2), 1u);    // major
    EXPECT_EQ(peek(f, 16, 2), 1u);   // minor
    EXPECT_EQ(peek(f, 18, 2), 0u);   // flags
    EXPECT_EQ(peek(f, 20, 4), 8u);   // sections
    EXPECT_EQ(peek(f, 24, 8), 845u); // total size
    EXPECT_EQ(peek(f, 8, 8), crc64({f.data() + 16, f.size() - 16}));
    // kind, flags, offset, size, count of each section, in kind order; the
    // 1.1 kinds (curve links, object name) are optional (flags 0).
    const uint64_t expect[8][5] = {{1, 1, 288, 24, 12}, {2, 1, 312, 32, 1},  {3, 1, 344, 48, 3},
                                   {4, 1, 392, 112, 4}, {5, 1, 504, 280, 7}, {6, 1, 784, 32, 4},
                                   {8, 0, 816, 24, 3},  {9, 0, 840, 5, 5}};
    for (int i = 0; i < 8; ++i) {
        const uint64_t e = 32 + 32 * i;
        EXPECT_EQ(peek(f, e, 4), expect[i][0]) << i;
        EXPECT_EQ(peek(f, e + 4, 4), expect[i][1]) << i;
        EXPECT_EQ(peek(f, e + 8, 8), expect[i][2]) << i;
        EXPECT_EQ(peek(f, e + 16, 8), expect[i][3]) << i;
        EXPECT_EQ(peek(f, e + 24, 8), expect[i][4]) << i;
    }
    const std::vector<SectionInfo> l = layout(sample_object());
    ASSERT_EQ(l.size(), 8u);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(l[i].offset, expect[i][2]);
}

TEST(ShobjLayout, LittleEndianValues) {
    const std::vector<uint8_t> f = sample_bytes();
    // identity: code hash 0x0123456789abcdef, low byte first
    const uint8_t hash[8] = {0xef, 0xcd, 0xab, 0x89, 0x67, 0x45, 0x23, 0x01};
    for (int i = 0; i < 8; ++i) EXPECT_EQ(f[288 + i], hash[i]);
    EXPECT_EQ(std::string(f.begin() + 300, f.begin() + 312), "sample_model");
    // frame: scale 2.5 = 0x4004000000000000
    const uint8_t scale[8] = {0, 0, 0, 0, 0, 0, 0x04, 0x40};
    for (int i = 0; i < 8; ++i) EXPECT_EQ(f[312 + i], scale[i]);
    // curve 1: pair 2, first 2, count 1, open
    EXPECT_EQ(peek(f, 360, 4), 2u);
    EXPECT_EQ(peek(f, 364, 4), 2u);
    EXPECT_EQ(peek(f, 368, 4), 1u);
    EXPECT_EQ(peek(f, 372, 4), 0u);
    EXPECT_EQ(peek(f, 356, 4), 1u); // curve 0 closed
    // region 2: var 3, first 3, count 3, lo 0.25 = 0x3fd0000000000000
    EXPECT_EQ(peek(f, 392 + 56, 4), 3u);
    EXPECT_EQ(peek(f, 392 + 56 + 12, 8), 0x3fd0000000000000u);
    // links: curve 0 none, none; curve 1 none, 2; curve 2 1, none
    const uint64_t links[6] = {0xffffffff, 0xffffffff, 0xffffffff, 2, 1, 0xffffffff};
    for (int i = 0; i < 6; ++i) EXPECT_EQ(peek(f, 816 + 4 * i, 4), links[i]) << i;
    EXPECT_EQ(std::string(f.begin() + 840, f.end()), "wheel");
}

TEST(ShobjCompatibility, Format10FileReads) {
    // A file the format 1.0 writer wrote (the fuzz seed, committed before
    // 1.1): read as the 1.0 sample, with unlinked curves and no name; written
    // again as 1.1, it keeps that content.
    Result<Loaded> r = read_file(SHAPES_SHOBJ_CORPUS_DIR "/sample.shobj");
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_EQ(r->minor, 0);
    EXPECT_EQ(r->sections.size(), 6u);
    EXPECT_TRUE(same(r->object, sample_object_1_0()));
    for (const curve::Curve& c : r->object.curves.curves) {
        EXPECT_EQ(c.prev, curve::no_curve);
        EXPECT_EQ(c.next, curve::no_curve);
    }
    EXPECT_TRUE(r->object.object_name.empty());
    EXPECT_NE(info_report(*r).find("object (unnamed)"), std::string::npos);
    Result<std::vector<uint8_t>> again = write(r->object);
    ASSERT_TRUE(again);
    Result<Loaded> back = read(*again);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->minor, format_minor);
    EXPECT_TRUE(same(back->object, r->object));

    // The same by construction: the 1.0 sample written as 1.1, without the
    // 1.1 sections, stamped 1.0.
    std::vector<RawSection> s = split(*write(sample_object_1_0()));
    ASSERT_EQ(s.size(), 8u);
    s.resize(6);
    Result<Loaded> old = read(assemble(s, 1, 0));
    ASSERT_TRUE(old) << old.error().to_string();
    EXPECT_TRUE(same(old->object, sample_object_1_0()));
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
    o.curves.regions[2].var = 4;
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_FALSE(w);
    EXPECT_EQ(w.error().offset, 392u + 2 * 28);
    EXPECT_NE(w.error().message.find("parameterization region 2"), std::string::npos);
    ASSERT_TRUE(validate(o));
    EXPECT_EQ(validate(o)->offset, 392u + 2 * 28);

    o = sample_object();
    o.curves.conv[4].lo = 0.4; // gap after conv 3, which ends at 0.375
    ASSERT_FALSE(write(o));
    EXPECT_NE(write(o).error().message.find("tile"), std::string::npos);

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
    ASSERT_EQ(fp.sections.size(), 8u);
    EXPECT_EQ(fp.sections[4].name, "conv regions");
    EXPECT_EQ(fp.sections[4].count, 7u);
    EXPECT_EQ(fp.sections[4].bytes, 280u);
    EXPECT_EQ(fp.sections[6].name, "curve links");
    EXPECT_EQ(fp.sections[6].bytes, 24u);
    EXPECT_EQ(fp.sections[7].name, "object name");
    EXPECT_EQ(fp.sections[7].bytes, 5u);
    EXPECT_EQ(fp.overhead, 288u);
    EXPECT_EQ(fp.data, 557u);
    EXPECT_EQ(fp.total, f.size());
    // The writer's layout accounts for the same bytes without writing.
    EXPECT_EQ(footprint(layout(sample_object())).total, f.size());

    const RegionStats st = region_stats(r->object.curves);
    EXPECT_EQ(st.param_regions_per_curve, (std::vector<uint32_t>{2, 1, 1}));
    EXPECT_EQ(st.conv_regions_per_param_region, (std::vector<uint32_t>{2, 1, 3, 1}));

    const std::string info = info_report(*r);
    for (const char* s :
         {"object wheel\n", "module sample_model", "0x0123456789abcdef", "3 CSG pairs",
          "format 1.1, 845 bytes", "conv regions", "curve links", "object name", "header and table",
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
