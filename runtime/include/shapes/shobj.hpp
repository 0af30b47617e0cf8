// The runtime object (.shobj): everything the run time needs for one object
// except its code -- the baked curves (shapes/curve.hpp), the spline data the
// generated code reads, and the trimmed patch domains (static domain
// triangles, shapes/trim.hpp) -- together with the identity of the generated
// code it was baked for.
//
// The byte layout is specified in runtime/object/format.hpp. In short: a
// 32-byte header (magic, format version, CRC-64 of everything after the
// checksum field, section count, total size), a table of 32-byte section
// entries (kind, flags, offset, size, element count), then the sections,
// contiguous and in table order. All integers and doubles are little-endian
// and are read and written byte by byte, never as dumped structs.
//
// Compatibility: a reader refuses a file of a newer major version; within a
// major version it skips sections of kinds it does not know unless they are
// flagged required. Adding a section kind is a minor version change; changing
// the layout of an existing one is a major one.
//
// The reader checks everything before it uses it and never reads outside the
// buffer it is given; bad input is reported as an Error (a message and the
// byte offset it concerns), never as an exception or a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "shapes/curve.hpp"
#include "shapes/trim.hpp"

namespace shapes::shobj {

inline constexpr uint16_t format_major = 2; // this code reads and writes this major version
// What this writer stamps: the lowest minor version that defines every
// section the file has (2 with trimmed domains, else 1 with start slopes,
// else 0, so that an older 2.x reader still reads a file without them).
inline constexpr uint16_t format_minor = 2;
// Format 1 (1.0, 1.1) stored every range, bound and link in full; format 2
// stores counts instead of ranges, the meeting points of convergence regions
// once, links between consecutive pieces as bits, and values in binary32
// where that is exact (format.hpp). This reader refuses a 1.x file and asks
// for the model to be baked again.

// Which generated code an object belongs to. The player compares it with its
// own code's before it uses the object (check_identity).
struct Identity {
    uint64_t code_hash = 0;  // code_hash() of the model's generated C++ text
    uint32_t pair_count = 0; // CSG pairs in the generated code's pair table
    std::string module;      // the generated module's name (printable ASCII, 1..255 bytes)
};

struct Object {
    Identity identity;
    // The object's name in the model (`object wheel = ...`): printable ASCII,
    // 0..255 bytes; empty when unknown (the section is optional).
    std::string object_name;
    curve::CurveSet curves;
    std::vector<double> spline; // opaque to this format; the compiler defines its layout
    // The trimmed patch domains of a CSG object; empty (no trim sections in
    // the file) for an object without CSG or baked before format 2.2.
    trim::TrimSet trim;
};

// Section kinds. Numbers are never reused; a new kind gets the next number.
enum class SectionKind : uint32_t {
    identity = 1,        // code hash, pair count, module name
    frame = 2,           // CurveSet scale and origin
    curves = 3,          // curve::Curve records
    param_regions = 4,   // curve::ParamRegion records
    conv_regions = 5,    // curve::ConvergenceRegion records
    spline = 6,          // opaque doubles
    trim_patches = 7,    // trim::PatchTrim records (format 2.2)
    curve_links = 8,     // curve::Curve next where the curve words do not give it
    object_name = 9,     // Object::object_name
    value_kinds = 10,    // which bounds are binary32, which binary64
    wide_starts = 11,    // start points not exact in binary32
    narrow_values = 12,  // bounds exact in binary32
    wide_values = 13,    // the other bounds
    start_slopes = 14,   // the start points' first-order terms (format 2.1)
    trim_vertices = 15,  // trim::Vertex records (format 2.2)
    trim_triangles = 16, // trim::Triangle records (format 2.2)
    curve_vertices = 17, // trim::CurveVertex records (format 2.2)
    curve_spans = 18,    // trim::Span records (format 2.2)
};

// One entry of a file's section table, as read or as the writer lays it out.
struct SectionInfo {
    uint32_t kind = 0;
    uint32_t flags = 0; // bit 0: required (a reader that does not know the kind must refuse)
    uint64_t offset = 0, size = 0, count = 0;
    bool known = false; // this reader knows the kind (else it was skipped)
};
inline constexpr uint32_t section_required = 1;

// Printable name of a section kind: "conv regions", or "section kind 42".
std::string section_name(uint32_t kind);

struct Error {
    uint64_t offset = 0; // the byte of the file the message is about
    std::string message;
    std::string to_string() const; // "byte 1234: message"
};

// A value or the reason there is none.
template <class T> class Result {
  public:
    Result(T value) : value_(std::move(value)) {}
    Result(Error error) : error_(std::move(error)) {}
    explicit operator bool() const { return value_.has_value(); }
    T& operator*() { return *value_; }
    const T& operator*() const { return *value_; }
    T* operator->() { return &*value_; }
    const T* operator->() const { return &*value_; }
    const Error& error() const { return error_; }

  private:
    std::optional<T> value_;
    Error error_;
};

struct Loaded {
    Object object;
    uint16_t minor = 0;                // the minor version that wrote the file
    uint64_t file_size = 0;            // bytes
    std::vector<SectionInfo> sections; // the file's table, skipped sections included
};

// Decodes and validates a whole .shobj image.
Result<Loaded> read(std::span<const uint8_t> bytes);
// Reads the file and then read(); messages are prefixed with the path.
Result<Loaded> read_file(const std::string& path);

// Checks that the object satisfies every invariant the reader checks; the
// error's offset is where the offending value would be in the written file.
std::optional<Error> validate(const Object& object);

// The exact bytes read() accepts; refuses (with validate's error) an object
// that violates an invariant, so a bad bake never reaches a file.
Result<std::vector<uint8_t>> write(const Object& object);
std::optional<Error> write_file(const std::string& path, const Object& object);

// The section table write() would produce for this object.
std::vector<SectionInfo> layout(const Object& object);

// CRC-64/XZ (ECMA-182 polynomial, reflected, init and final xor all ones):
// the file checksum. crc64 of "123456789" is 0x995dc9bbdf1939fa.
uint64_t crc64(std::span<const uint8_t> bytes, uint64_t crc = 0);
// The identity hash of generated code: crc64 of the text.
uint64_t code_hash(std::string_view generated_text);

// Refuses an object baked for other code: a message naming both identities.
std::optional<std::string> check_identity(const Object& object, const Identity& code);

// Byte accounting (the paper's Table 1 "data" column is `data`).
struct Footprint {
    struct Section {
        std::string name;
        uint64_t count = 0, bytes = 0;
    };
    std::vector<Section> sections; // in table order
    uint64_t overhead = 0;         // header and section table
    uint64_t data = 0;             // sum of the sections
    uint64_t total = 0;            // the file: overhead + data
};
Footprint footprint(std::span<const SectionInfo> sections);

// Distribution of regions (paper Figs. 10 and 11).
struct RegionStats {
    std::vector<uint32_t> param_regions_per_curve;       // one entry per curve
    std::vector<uint32_t> conv_regions_per_param_region; // one entry per region
};
RegionStats region_stats(const curve::CurveSet& curves);

// The `shapesc info` text: identity, footprint table, region statistics.
std::string info_report(const Loaded& loaded);

} // namespace shapes::shobj
