// The reader refuses truncated, corrupted, foreign and hostile files, with a
// message and an offset, without exceptions, overruns or huge allocations.
// Most corruptions are tested twice: as they are (the checksum catches them)
// and with the checksum recomputed afterwards, so that the structural
// validation is tested on its own.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <gtest/gtest.h>
#include <limits>

#include "allocation_probe.hpp"
#include "sample.hpp"

namespace shapes::shobj::test {
namespace {

std::vector<uint8_t> sample_bytes() {
    return *write(sample_object());
}

// Offsets in the sample (roundtrip_test checks them).
constexpr uint64_t table = 32, identity_at = 416, frame_at = 440, curves_at = 472, regions_at = 496,
                   conv_at = 512, spline_at = 596, links_at = 628, name_at = 628, kinds_at = 633,
                   wide_at = 635, narrow_at = 719, widev_at = 759, file_size = 767;
constexpr int curves_entry = 2, regions_entry = 3, conv_entry = 4, links_entry = 6, name_entry = 7,
              kinds_entry = 8, wide_entry = 9, narrow_entry = 10, widev_entry = 11;
constexpr uint64_t entry(int i) {
    return table + 32 * uint64_t(i);
}

// Reads and expects a refusal whose message contains `what` at `offset`.
void expect_refused(const std::vector<uint8_t>& f, const std::string& what, uint64_t offset) {
    Result<Loaded> r = read(f);
    ASSERT_FALSE(r) << "accepted; expected: " << what;
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().to_string();
    EXPECT_EQ(r.error().offset, offset) << r.error().to_string();
}

// Applies a corruption, recomputes the checksum, expects the refusal.
template <class F>
void expect_structural_refusal(F corrupt, const std::string& what, uint64_t offset) {
    std::vector<uint8_t> f = sample_bytes();
    corrupt(f);
    fix_checksum(f);
    expect_refused(f, what, offset);
}

TEST(ShobjTruncation, EveryLengthRefused) {
    const std::vector<uint8_t> f = sample_bytes();
    for (size_t n = 0; n < f.size(); ++n) {
        std::vector<uint8_t> t(f.begin(), f.begin() + n);
        Result<Loaded> r = read(t);
        ASSERT_FALSE(r) << "accepted a truncation to " << n << " bytes";
        EXPECT_NE(r.error().message.find("truncated"), std::string::npos)
            << n << ": " << r.error().to_string();
        EXPECT_LE(r.error().offset, n);
    }
}

TEST(ShobjTruncation, EveryLengthRefusedWithHeaderAndChecksumFixed) {
    // A truncation the header agrees with: total size and checksum rewritten,
    // so only the section table and the sections can tell.
    const std::vector<uint8_t> f = sample_bytes();
    for (size_t n = 32; n < f.size(); ++n) {
        std::vector<uint8_t> t(f.begin(), f.begin() + n);
        poke(t, 24, n, 8);
        fix_checksum(t);
        Result<Loaded> r = read(t);
        ASSERT_FALSE(r) << "accepted a consistent truncation to " << n << " bytes";
        EXPECT_LE(r.error().offset, n) << r.error().to_string();
    }
}

TEST(ShobjBitFlip, EveryBitRefused) {
    const std::vector<uint8_t> f = sample_bytes();
    for (size_t i = 0; i < f.size(); ++i)
        for (int bit = 0; bit < 8; ++bit) {
            std::vector<uint8_t> c = f;
            c[i] ^= uint8_t(1u << bit);
            Result<Loaded> r = read(c);
            ASSERT_FALSE(r) << "accepted a flip of bit " << bit << " of byte " << i;
            EXPECT_FALSE(r.error().message.empty());
            EXPECT_LE(r.error().offset, f.size());
        }
}

// The sample with start slopes on regions 1 and 5 (format 2.1): a start
// slopes section of two entries at the end, its table entry after the
// others.
Object sloped_object() {
    Object o = sample_object();
    o.curves.conv[1].slope = {0.5, -0.25, double(0.1f)};
    o.curves.conv[5].slope = {0.0, 1.0, 0.0};
    return o;
}

TEST(ShobjTruncation, SlopedEveryLengthRefused) {
    const std::vector<uint8_t> f = *write(sloped_object());
    ASSERT_EQ(f.size(), 767u + 32 + 32);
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
}

TEST(ShobjBitFlip, SlopedEveryBitRefused) {
    // Every flip caught by the checksum; and with the checksum recomputed,
    // every flip in the start slopes section refused or read as another
    // object whose canonical encoding is exactly the corrupted file.
    const std::vector<uint8_t> f = *write(sloped_object());
    const Object original = sloped_object();
    size_t refused = 0, accepted = 0;
    for (size_t i = 0; i < f.size(); ++i)
        for (int bit = 0; bit < 8; ++bit) {
            std::vector<uint8_t> c = f;
            c[i] ^= uint8_t(1u << bit);
            ASSERT_FALSE(read(c)) << "accepted a flip of bit " << bit << " of byte " << i;
            if (i < f.size() - 32) continue;
            fix_checksum(c);
            Result<Loaded> r = read(c);
            if (!r) {
                ++refused;
                EXPECT_LE(r.error().offset, f.size());
                continue;
            }
            ++accepted;
            EXPECT_FALSE(same(r->object, original)) << "byte " << i << " bit " << bit << " ignored";
            Result<std::vector<uint8_t>> again = write(r->object);
            ASSERT_TRUE(again) << again.error().to_string();
            EXPECT_EQ(*again, c) << "byte " << i << " bit " << bit;
        }
    EXPECT_GT(refused, 0u);
    EXPECT_GT(accepted, 0u);
}

TEST(ShobjBitFlip, StructuralValidationAloneEveryBit) {
    // Every bit flip after the checksum field, with the checksum recomputed.
    // Header and table: always refused, except the minor version, which a
    // reader accepts and reports, and the kind of the optional section (the
    // object name): a flip that makes it a kind this reader does not know
    // makes it an unknown optional section, which a reader skips by design
    // (forward compatibility) -- only the checksum catches that, and the
    // object read is the sample without a name. Section
    // data: refused, or accepted as a different object whose canonical
    // encoding is exactly the corrupted file (so no byte is silently ignored,
    // and the format has one encoding per object).
    const std::vector<uint8_t> f = sample_bytes();
    const Object original = sample_object();
    size_t refused = 0, accepted = 0, skipped = 0;
    for (size_t i = 16; i < f.size(); ++i)
        for (int bit = 0; bit < 8; ++bit) {
            std::vector<uint8_t> c = f;
            c[i] ^= uint8_t(1u << bit);
            fix_checksum(c);
            Result<Loaded> r = read(c);
            if (!r) {
                ++refused;
                EXPECT_FALSE(r.error().message.empty());
                EXPECT_LE(r.error().offset, f.size());
                continue;
            }
            ++accepted;
            if (i == 16 || i == 17) {
                EXPECT_EQ(r->minor, peek(c, 16, 2));
                EXPECT_TRUE(same(r->object, original));
                continue;
            }
            if (i >= entry(name_entry) && i < entry(name_entry) + 4) {
                ASSERT_FALSE(r->sections[name_entry].known) << "byte " << i << " bit " << bit;
                Object unnamed = original;
                unnamed.object_name.clear();
                EXPECT_TRUE(same(r->object, unnamed)) << "byte " << i << " bit " << bit;
                ++skipped;
                continue;
            }
            ASSERT_GE(i, identity_at)
                << "accepted a flip of bit " << bit << " of header/table byte " << i;
            EXPECT_FALSE(same(r->object, original)) << "byte " << i << " bit " << bit << " ignored";
            Result<std::vector<uint8_t>> again = write(r->object);
            ASSERT_TRUE(again);
            EXPECT_EQ(*again, c) << "byte " << i << " bit " << bit;
        }
    // Index and count fields, the section table and the header must make
    // most flips refusals; doubles and the hash make the rest acceptances.
    EXPECT_GT(refused, 0u);
    EXPECT_GT(accepted, skipped);
    EXPECT_GT(skipped, 0u);
    std::printf("structural: %zu flips refused, %zu accepted as other valid objects (%zu of them "
                "optional sections turned unknown and skipped)\n",
                refused, accepted, skipped);
}

TEST(ShobjBitFlip, IndexFieldsAlwaysRefused) {
    // The counts of curves and regions are never left valid by a single
    // flip: they must add up to the next section's count. Nor are the
    // indices of the wide starts (ascending, and the region they name must
    // have zero floats) or the value kinds (they must add up to the values'
    // counts). The link bits are not among them: clearing curve 1's, or
    // making curve 2 close the run 1..2, gives another valid object (the
    // structural test checks it is then exactly that object's encoding).
    const std::vector<uint8_t> f = sample_bytes();
    std::vector<std::pair<uint64_t, int>> fields; // byte, first bit of the field
    for (int c = 0; c < 3; ++c) {
        fields.push_back({curves_at + 8 * c + 4, 3}); // the count above the closed and link bits
        fields.push_back({wide_at + 28 * c, 0});
    }
    for (int r = 0; r < 4; ++r) fields.push_back({regions_at + 4 * r, 2}); // above the variable
    for (auto [at, from] : fields)
        for (int bit = from; bit < 32; ++bit) {
            std::vector<uint8_t> c = f;
            c[at + bit / 8] ^= uint8_t(1u << (bit % 8));
            fix_checksum(c);
            Result<Loaded> r = read(c);
            EXPECT_FALSE(r) << "field at byte " << at << " bit " << bit;
        }
    for (int bit = 0; bit < 16; ++bit) {
        std::vector<uint8_t> c = f;
        c[kinds_at + bit / 8] ^= uint8_t(1u << (bit % 8));
        fix_checksum(c);
        EXPECT_FALSE(read(c)) << "value kind bit " << bit;
    }
}

TEST(ShobjHeader, NotAShobj) {
    std::vector<uint8_t> f = sample_bytes();
    f[3] = 'X';
    expect_refused(f, "not a .shobj file", 3);
    expect_refused({'P', 'K', 3, 4}, "not a .shobj file", 0);
    expect_refused({}, "truncated", 0);
    expect_refused({'S', 'H', 'O'}, "truncated", 3);
}

TEST(ShobjHeader, NewerMajorVersionRefused) {
    std::vector<uint8_t> f = sample_bytes();
    poke(f, 6, 3, 2);
    expect_refused(f, "made by a newer shapes (format 3, this reader reads format 2)", 6);
    // Only the magic and the major version are read for that verdict: a newer
    // format may change everything after them.
    expect_refused({'S', 'H', 'O', 'B', 'J', 0, 7, 0},
                   "made by a newer shapes (format 7, this reader reads format 2)", 6);
    poke(f, 6, 1, 2);
    expect_refused(f, "made by an older shapes (format 1, this reader reads format 2): bake", 6);
    poke(f, 6, 0xffff, 2);
    expect_refused(f, "format 65535", 6);
    poke(f, 6, 0, 2);
    expect_refused(f, "format version 0 does not exist", 6);
}

TEST(ShobjHeader, NewerMinorVersionAccepted) {
    std::vector<uint8_t> f = sample_bytes();
    poke(f, 16, 9, 2);
    fix_checksum(f);
    Result<Loaded> r = read(f);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_EQ(r->minor, 9);
}

TEST(ShobjHeader, SizeAndChecksum) {
    std::vector<uint8_t> f = sample_bytes();
    f.push_back(0);
    expect_refused(f, "1 bytes follow the end of the object", file_size);
    f = sample_bytes();
    poke(f, 24, file_size + 1, 8);
    expect_refused(f, "truncated: the header says the file is 768 bytes", file_size);
    f = sample_bytes();
    poke(f, 24, ~uint64_t(0), 8);
    expect_refused(f, "truncated", file_size);
    f = sample_bytes();
    f[500] ^= 0x10;
    expect_refused(f, "checksum mismatch", 8);
    expect_structural_refusal([](auto& f) { poke(f, 18, 1, 2); }, "unknown header flags 1", 18);
}

TEST(ShobjTable, HostileCountsAndOffsets) {
    reset_largest_allocation();
    expect_structural_refusal([](auto& f) { poke(f, 20, 0xffffffff, 4); },
                              "section count 4294967295", 20);
    expect_structural_refusal([](auto& f) { poke(f, 20, 7, 4); },
                              "starts at byte 416, but must start at 256", entry(0) + 8);
    // count * 8 wraps around to the real size.
    expect_structural_refusal([](auto& f) { poke(f, entry(2) + 24, (uint64_t(1) << 61) + 3, 8); },
                              "elements of 8 bytes do not make its 24 bytes", entry(2) + 24);
    expect_structural_refusal(
        [](auto& f) { poke(f, entry(regions_entry) + 24, (uint64_t(1) << 62) + 4, 8); },
        "elements of 4 bytes do not make its 16 bytes", entry(regions_entry) + 24);
    expect_structural_refusal([](auto& f) { poke(f, entry(name_entry) + 24, ~uint64_t(0), 8); },
                              "elements of 1 bytes do not make its 5 bytes",
                              entry(name_entry) + 24);
    expect_structural_refusal([](auto& f) { poke(f, entry(5) + 24, ~uint64_t(0), 8); },
                              "do not make its 32 bytes", entry(5) + 24);
    expect_structural_refusal([](auto& f) { poke(f, entry(wide_entry) + 24, ~uint64_t(0), 8); },
                              "elements of 28 bytes do not make its 84 bytes",
                              entry(wide_entry) + 24);
    expect_structural_refusal([](auto& f) { poke(f, entry(links_entry) + 24, 1, 8); },
                              "elements of 8 bytes do not make its 0 bytes",
                              entry(links_entry) + 24);
    // offset + size wraps around.
    expect_structural_refusal(
        [](auto& f) {
            poke(f, entry(5) + 8, ~uint64_t(0) - 15, 8);
            poke(f, entry(5) + 16, 48, 8);
        },
        "must start at 596", entry(5) + 8);
    expect_structural_refusal([](auto& f) { poke(f, entry(5) + 16, ~uint64_t(0), 8); },
                              "run past the end of the file", entry(5) + 16);
    expect_structural_refusal([](auto& f) { poke(f, entry(0) + 16, ~uint64_t(0) - 11, 8); },
                              "run past the end of the file", entry(0) + 16);
    // Identity: size < 12, and a count that does not fit.
    expect_structural_refusal([](auto& f) { poke(f, entry(0) + 24, ~uint64_t(0), 8); },
                              "cannot hold 12 + a", entry(0) + 24);
    // The largest counts the words hold.
    expect_structural_refusal([](auto& f) { poke(f, curves_at + 4, 0xfffffff9, 4); },
                              "curve 0: parameterization regions 0 + 536870911 run past the 4 "
                              "there are",
                              curves_at + 4);
    expect_structural_refusal([](auto& f) { poke(f, regions_at, 0xffffffff, 4); },
                              "convergence regions 0 + 1073741823 run past the 7 there are",
                              regions_at);
    EXPECT_LT(largest_allocation(), size_t(4096));
}

TEST(ShobjTable, AllocationAtMostEightTimesTheFile) {
    // A curve claiming 100 000 regions and the 400 000 bytes of region words
    // it needs (each with no convergence region): decoded as 32-byte
    // ParamRegions before the first one is refused.
    constexpr uint64_t n = 100000;
    std::vector<RawSection> s = split(sample_bytes());
    std::vector<uint8_t>& curves = s[curves_entry].payload;
    curves.resize(8); // curve 0 only: open, n regions
    s[curves_entry].count = 1;
    poke(curves, 4, n << 3, 4);
    s[regions_entry].payload.assign(4 * n, 0);
    s[regions_entry].count = n;
    const std::vector<uint8_t> f = assemble(s);
    reset_largest_allocation();
    Result<Loaded> r = read(f);
    const size_t largest = largest_allocation();
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("has no convergence regions"), std::string::npos)
        << r.error().to_string();
    EXPECT_GT(largest, 4 * n); // the test reaches the decoding
    EXPECT_LE(largest, 8 * f.size());
}

TEST(ShobjValidation, OverlappingRangesRefusedWithoutQuadraticWork) {
    // 3000 regions that all claim the same 3000 convergence regions: the
    // writer's layout of the refused object must not walk 3000 x 3000 bounds.
    Object o = sample_object();
    curve::CurveSet& cs = o.curves;
    constexpr uint32_t n = 3000;
    cs.curves = {{0, 0, n, false}};
    cs.regions.assign(n, {0, 0.0, 1.0, 0, n});
    cs.conv.assign(n, {0.0, 1.0, {1.0, 1.0, 1.0}});
    reset_largest_allocation();
    std::optional<Error> e = validate(o);
    ASSERT_TRUE(e);
    EXPECT_NE(e->message.find("parameterization region 1: its convergence regions start at 0, "
                              "but must start at 3000"),
              std::string::npos)
        << e->to_string();
    EXPECT_LT(largest_allocation(), size_t(1) << 20);
}

TEST(ShobjTable, SectionsMustBeContiguous) {
    std::vector<RawSection> s = split(sample_bytes());
    // A gap: the frame section one byte later than the identity ends.
    std::vector<uint8_t> f = assemble(s);
    poke(f, entry(1) + 8, frame_at + 1, 8);
    fix_checksum(f);
    expect_refused(f, "starts at byte 441, but must start at 440", entry(1) + 8);
    // Overlap.
    f = assemble(s);
    poke(f, entry(2) + 8, curves_at - 8, 8);
    fix_checksum(f);
    expect_refused(f, "must start at 472", entry(2) + 8);
    // Bytes after the last section that the header's total size includes.
    s[5].payload.resize(s[5].payload.size() - 8); // spline: 3 doubles
    s[5].count = 3;
    f = assemble(s);
    f.insert(f.end(), 8, 0);
    poke(f, 24, f.size(), 8);
    fix_checksum(f);
    expect_refused(f, "follow the last section and belong to none", file_size - 8);
}

TEST(ShobjTable, UnknownOptionalSectionSkipped) {
    std::vector<RawSection> s = split(sample_bytes());
    s.insert(s.begin() + 3, RawSection{99, 0, 7, std::vector<uint8_t>(13, 0xab)});
    s.push_back(RawSection{100, 0, 0, {}});
    Result<Loaded> r = read(assemble(s, 2, 3));
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(same(r->object, sample_object()));
    EXPECT_EQ(r->minor, 3);
    ASSERT_EQ(r->sections.size(), 14u);
    EXPECT_FALSE(r->sections[3].known);
    EXPECT_EQ(r->sections[3].kind, 99u);
    EXPECT_EQ(r->sections[3].size, 13u);
    const Footprint fp = footprint(r->sections);
    EXPECT_EQ(fp.sections[3].name, "section kind 99 (skipped)");
    EXPECT_EQ(fp.total, r->file_size);
}

TEST(ShobjTable, UnknownRequiredSectionRefused) {
    std::vector<RawSection> s = split(sample_bytes());
    s.insert(s.begin() + 1, RawSection{99, 1, 1, {1, 2, 3}});
    expect_refused(assemble(s), "section 1 (section kind 99) is required", entry(1));
}

TEST(ShobjTable, KnownSectionRules) {
    std::vector<RawSection> s = split(sample_bytes());
    std::vector<RawSection> t = s;
    t.erase(t.begin() + 2);
    expect_refused(assemble(t), "no curves section", 32);
    t = s;
    t.insert(t.begin() + 3, t[2]);
    expect_refused(assemble(t), "a second curves section", entry(3));
    t = s;
    t[1].flags = 0;
    expect_refused(assemble(t), "section 1 (frame): flags 0, format 2 defines 1", entry(1) + 4);
    t = s;
    t[1].flags = 3;
    expect_refused(assemble(t), "unknown flags 3", entry(1) + 4);
    t = s;
    t[1].count = 2;
    t[1].payload.resize(64);
    expect_refused(assemble(t), "2 frames, must be 1", entry(1) + 24);
    t = s;
    t[name_entry].flags = 1;
    expect_refused(assemble(t), "section 7 (object name): flags 1, format 2 defines 0",
                   entry(name_entry) + 4);
    // Every required section but the spline must be there, even empty.
    for (int k : {links_entry, kinds_entry, wide_entry, narrow_entry, widev_entry}) {
        t = s;
        const std::string name = section_name(t[k].kind);
        t.erase(t.begin() + k);
        expect_refused(assemble(t), "no " + name + " section", 32);
    }
    // The spline section may be absent.
    t = s;
    t.erase(t.begin() + 5);
    Result<Loaded> r = read(assemble(t));
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(r->object.spline.empty());
    // So may the object name, and the table need not be in kind order.
    t = s;
    std::swap(t[0], t[4]);
    t.erase(t.begin() + name_entry);
    r = read(assemble(t));
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_TRUE(r->object.object_name.empty());
    EXPECT_EQ(r->object.curves.curves[1].next, 2u);
}

TEST(ShobjValidation, CurveSetInvariants) {
    const uint64_t c0 = curves_at, c1 = curves_at + 8, r0 = regions_at, r1 = regions_at + 4,
                   r2 = regions_at + 8, v3 = conv_at + 36, w1 = wide_at + 28;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    auto u32 = [](uint64_t at, uint32_t v) { return [=](auto& f) { poke(f, at, v, 4); }; };
    auto f64 = [](uint64_t at, double v) { return [=](auto& f) { poke_f64(f, at, v); }; };
    auto f32 = [](uint64_t at, float v) { return [=](auto& f) { poke_f32(f, at, v); }; };

    // Curves: pair, and the word (closed | next follows << 1 | closes run
    // << 2 | count << 3).
    expect_structural_refusal(u32(c1, 3), "curve 1: CSG pair 3 is not below the 3 pairs", c1);
    expect_structural_refusal(u32(c1 + 4, 2), "curve 1: has no parameterization regions", c1 + 4);
    expect_structural_refusal(u32(c1 + 4, 2 | 4 << 3),
                              "curve 1: parameterization regions 2 + 4 run past the 4", c1 + 4);
    expect_structural_refusal(u32(c0 + 4, 1 | 1 << 3),
                              "the curves hold 3 parameterization regions, the section 4",
                              entry(regions_entry) + 24);
    expect_structural_refusal(u32(c1 + 4, 6 | 1 << 3), "curve 1: both link bits set", c1 + 4);
    expect_structural_refusal(u32(c1 + 8 + 4, 2 | 1 << 3),
                              "curve 2: the last curve links to the following one", c1 + 12);
    expect_structural_refusal(u32(c1 + 4, 4 | 1 << 3),
                              "curve 1: closes a run of pieces it alone is in", c1 + 4);
    expect_structural_refusal(u32(c0 + 4, 3 | 2 << 3),
                              "curve 0: is closed (a whole curve), but its next links to curve 1",
                              c0 + 4);
    // Curve 2 closes the run 1..2: a loop of two pieces, valid.
    {
        std::vector<uint8_t> f = sample_bytes();
        poke(f, c1 + 12, 4 | 1 << 3, 4);
        fix_checksum(f);
        Result<Loaded> r = read(f);
        ASSERT_TRUE(r) << r.error().to_string();
        EXPECT_EQ(r->object.curves.curves[2].next, 1u);
        EXPECT_EQ(r->object.curves.curves[1].prev, 2u);
    }
    // Parameterization regions: var | count << 2.
    expect_structural_refusal(u32(r1, 2), "parameterization region 1: has no convergence", r1);
    expect_structural_refusal(u32(r2, 3 | 5 << 2), "convergence regions 3 + 5 run past the 7", r2);
    expect_structural_refusal(u32(r0, 0 | 1 << 2),
                              "the parameterization regions hold 6 convergence regions, the "
                              "section 7",
                              entry(conv_entry) + 24);
    // Bounds (narrow: 0, 0.5, 1 | 1 | 0.25, 0.375, 0.5, 0.75 | 0, 2; wide:
    // -1.1). Out of order, a region or a convergence region ends before it
    // starts.
    expect_structural_refusal(f32(narrow_at + 4, 1.5f), "convergence region 1: lo 1.5 > hi 1",
                              narrow_at + 4);
    expect_structural_refusal(f32(narrow_at + 20, 0.625f),
                              "convergence region 4: lo 0.625 > hi 0.5", narrow_at + 20);
    expect_structural_refusal(f32(narrow_at + 36, -1.0f), "parameterization region 3: lo 0 > hi -1",
                              narrow_at + 32);
    expect_structural_refusal(f64(widev_at, 1.1),
                              "parameterization region 1: lo 1.1000000000000001 > hi 1", widev_at);
    expect_structural_refusal(f64(widev_at, nan), "parameterization region 1: lo is nan", widev_at);
    expect_structural_refusal(f64(widev_at, -1.0), "wide value 0 is exact in binary32", widev_at);
    expect_structural_refusal(f32(narrow_at + 8, std::numeric_limits<float>::infinity()),
                              "narrow value 2 is not finite", narrow_at + 8);
    expect_structural_refusal([](auto& f) { f[kinds_at + 1] = 0x08; },
                              "value kinds: bit 3 is past the last bound", kinds_at + 1);
    expect_structural_refusal([](auto& f) { f[kinds_at] = 0x09; },
                              "10 narrow and 1 wide values, but the value kinds say 9 and 2",
                              entry(widev_entry) + 24);
    {
        std::vector<RawSection> s = split(sample_bytes());
        s[kinds_entry].count = 1;
        s[kinds_entry].payload.resize(1);
        expect_refused(assemble(s), "1 bytes of value kinds for 11 bounds",
                       entry(kinds_entry) + 24);
    }
    // Start points: binary32 ones finite; wide ones ascending, in range,
    // over zero floats, not exact in binary32, finite.
    expect_structural_refusal(f32(v3 + 4, std::numeric_limits<float>::quiet_NaN()),
                              "convergence region 3: start[1] is not finite", v3 + 4);
    expect_structural_refusal(f32(v3 + 8, std::numeric_limits<float>::infinity()),
                              "convergence region 3: start[2] is not finite", v3 + 8);
    expect_structural_refusal(
        u32(w1, 0), "wide start 1: convergence region 0, not after the entry before it", w1);
    expect_structural_refusal(u32(wide_at + 56, 7),
                              "wide start 2: convergence region 7, but there are 7", wide_at + 56);
    expect_structural_refusal(u32(wide_at + 56, 3),
                              "convergence region 3: its start is in wide starts, so its three "
                              "floats must be 0",
                              v3 + 2); // 1.0f is 00 00 80 3f
    expect_structural_refusal(f32(conv_at + 16, -0.0f),
                              "convergence region 1: its start is in wide starts", conv_at + 19);
    expect_structural_refusal(
        [=](auto& f) {
            for (int d = 0; d < 3; ++d) poke_f64(f, w1 + 4 + 8 * d, 0.5 * d);
        },
        "wide start 1: convergence region 1's start is exact in binary32", w1 + 4);
    expect_structural_refusal(f64(w1 + 12, nan), "convergence region 1: start[1] is nan", w1 + 12);
    expect_structural_refusal(f64(w1 + 20, -inf), "convergence region 1: start[2] is -inf",
                              w1 + 20);
    // The rest.
    expect_structural_refusal(f64(frame_at, 0.0), "scale is 0, must be finite and positive",
                              frame_at);
    expect_structural_refusal(f64(frame_at, -1.0), "scale is -1", frame_at);
    expect_structural_refusal(f64(frame_at + 16, inf), "origin[1] is inf", frame_at + 16);
    expect_structural_refusal(f64(spline_at + 8, nan), "spline value 1 is nan", spline_at + 8);
    expect_structural_refusal([](auto& f) { f[identity_at + 12 + 6] = '\n'; },
                              "module name byte 6 is 10, not printable ASCII", identity_at + 18);
    expect_structural_refusal([](auto& f) { f[name_at + 2] = ' '; },
                              "object name byte 2 is 32, not printable ASCII", name_at + 2);
}

// The link records, on an object that needs them: curves 0 -> 2 and 3 -> 1,
// one region each.
Object linked_object() {
    Object o = sample_object();
    curve::CurveSet& cs = o.curves;
    cs.curves = {{0, 0, 1, false, curve::no_curve, 2},
                 {1, 1, 1, false, 3, curve::no_curve},
                 {2, 2, 1, false, 0, curve::no_curve},
                 {1, 3, 1, false, curve::no_curve, 1}};
    return o;
}

TEST(ShobjValidation, CurveLinks) {
    const std::vector<uint8_t> good = *write(linked_object());
    Result<Loaded> ok = read(good);
    ASSERT_TRUE(ok) << ok.error().to_string();
    const SectionInfo& links = ok->sections[links_entry];
    ASSERT_EQ(links.count, 2u);
    const uint64_t l0 = links.offset, l1 = links.offset + 8;
    EXPECT_EQ(peek(good, l0, 4), 0u);
    EXPECT_EQ(peek(good, l0 + 4, 4), 2u);
    EXPECT_EQ(peek(good, l1, 4), 3u);
    EXPECT_EQ(peek(good, l1 + 4, 4), 1u);
    auto refused = [&](uint64_t at, uint32_t v, const std::string& what, uint64_t offset) {
        std::vector<uint8_t> f = good;
        poke(f, at, v, 4);
        fix_checksum(f);
        expect_refused(f, what, offset);
    };
    refused(l1, 0, "link 1: curve 0, not after the link before it", l1);
    refused(l1, 4, "link 1: curve 4, but there are 4 curves", l1);
    refused(l1 + 4, 9, "link 1: next is curve 9, but there are 4 curves", l1 + 4);
    refused(l1 + 4, 2, "link 1: curve 2 already has a prev", l1 + 4);
    refused(l1 + 4, 3, "link 1: links curve 3 to itself", l1 + 4);
    refused(l0 + 4, 1, "link 0: curve 0's next is the following curve: that is its word's bit",
            l0 + 4);
    // Curve 0's word says its next follows: its record is a second next.
    {
        std::vector<uint8_t> f = good;
        const uint64_t w0 = ok->sections[curves_entry].offset + 4;
        poke(f, w0, peek(f, w0, 4) | 2, 4);
        fix_checksum(f);
        expect_refused(f, "link 0: curve 0's word already gives its next", l0);
    }
    // In memory, a link the other end does not agree with.
    Object o = linked_object();
    o.curves.curves[2].prev = curve::no_curve;
    ASSERT_FALSE(write(o));
    EXPECT_NE(
        write(o).error().message.find("curve 0: next is curve 2, whose prev is none, not curve 0"),
        std::string::npos)
        << write(o).error().to_string();
    o = linked_object();
    o.curves.curves[0].next = 0;
    EXPECT_NE(write(o).error().message.find("curve 0: next links the curve to itself"),
              std::string::npos);
    o = linked_object();
    o.curves.curves[1].prev = 7;
    EXPECT_NE(write(o).error().message.find("curve 1: prev is curve 7, but there are 4 curves"),
              std::string::npos);
}

TEST(ShobjValidation, ObjectNameLength) {
    Object o = sample_object();
    o.object_name = std::string(255, 'n');
    Result<std::vector<uint8_t>> w = write(o);
    ASSERT_TRUE(w) << w.error().to_string();
    Result<Loaded> r = read(*w);
    ASSERT_TRUE(r) << r.error().to_string();
    EXPECT_EQ(r->object.object_name, o.object_name);
    o.object_name += 'n';
    ASSERT_FALSE(write(o));
    EXPECT_NE(write(o).error().message.find("object name is 256 bytes long, at most 255"),
              std::string::npos);
    std::vector<RawSection> s = split(*w);
    s[name_entry].payload.push_back('n');
    s[name_entry].count = 256;
    expect_refused(assemble(s), "object name is 256 bytes long, at most 255", name_at);
}

TEST(ShobjValidation, LinkedObjectTruncationsAndFlips) {
    // The same cleanliness as the sample's on a file with link records.
    const std::vector<uint8_t> f = *write(linked_object());
    for (size_t n = 0; n < f.size(); ++n) {
        std::vector<uint8_t> t(f.begin(), f.begin() + n);
        EXPECT_FALSE(read(t)) << n;
    }
    for (size_t i = 16; i < f.size(); ++i)
        for (int bit = 0; bit < 8; ++bit) {
            std::vector<uint8_t> c = f;
            c[i] ^= uint8_t(1u << bit);
            EXPECT_FALSE(read(c)) << i << " " << bit; // the checksum
            fix_checksum(c);
            Result<Loaded> r = read(c);
            if (r && !(i >= 16 && i < 18)) {
                Result<std::vector<uint8_t>> again = write(r->object);
                ASSERT_TRUE(again);
                if (r->sections.size() == 12 && r->sections[name_entry].known) {
                    EXPECT_EQ(*again, c) << "byte " << i << " bit " << bit;
                }
            }
        }
}

TEST(ShobjValidation, ModuleNameLength) {
    std::vector<RawSection> s = split(sample_bytes());
    s[0].payload.resize(12);
    s[0].count = 0;
    expect_refused(assemble(s), "module name is 0 bytes long, must be 1 to 255", identity_at + 12);
    s[0].payload.resize(12 + 256, 'a');
    s[0].count = 256;
    expect_refused(assemble(s), "module name is 256 bytes long", identity_at + 12);
}

} // namespace
} // namespace shapes::shobj::test
