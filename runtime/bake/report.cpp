// The bake's report: the JSON `shapesc bake --json` writes (one document per
// object) and the one-line text of a Diagnostic. The JSON is written by hand:
// strings are escaped per RFC 8259 (quote, backslash and every control
// character; bytes >= 0x80 pass through, so UTF-8 names stay readable and
// other bytes are the caller's), and a number that is not finite -- a
// statistic with no samples, an unbounded box side -- is written as null,
// which is what JSON has for "no number". Doubles are written with 17
// significant digits, so they read back as the same double.
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "abi.hpp"
#include "shapes/bake.hpp"

namespace shapes::bake {

// Not the report, but the library's one piece that the bake program checks
// before calling into it (abi.hpp): here, in a file every build of the
// library has.
uint64_t abi::library_fingerprint() {
    return fingerprint();
}

namespace {

void json_string(std::string& out, const std::string& s) {
    out += '"';
    for (unsigned char c : s) {
        switch (c) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\r':
            out += "\\r";
            break;
        case '\t':
            out += "\\t";
            break;
        case '\b':
            out += "\\b";
            break;
        case '\f':
            out += "\\f";
            break;
        default:
            if (c < 0x20 || c == 0x7f) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
                out += buf;
            } else {
                out += char(c);
            }
        }
    }
    out += '"';
}

void json_number(std::string& out, double v) {
    if (!std::isfinite(v)) {
        out += "null";
        return;
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    out += buf;
}

void json_uint(std::string& out, uint64_t v) {
    out += std::to_string(v);
}

// "key": with the separator before it unless it is the first of its object.
// The report's top level has one key per line (multiline), nested objects
// stay on one.
struct Object {
    std::string& out;
    bool multiline = false;
    bool first = true;
    explicit Object(std::string& o, bool lines = false) : out(o), multiline(lines) { out += '{'; }
    void key(const char* k) {
        if (!first) out += ',';
        out += multiline ? "\n  " : (first ? "" : " ");
        first = false;
        json_string(out, k);
        out += ": ";
    }
    void close() { out += multiline ? "\n}" : "}"; }
};

template <class T> void json_uint_list(std::string& out, const std::vector<T>& v) {
    out += '[';
    for (size_t i = 0; i < v.size(); ++i) {
        if (i) out += ", ";
        json_uint(out, v[i]);
    }
    out += ']';
}

void json_diagnostic(std::string& out, const Diagnostic& d) {
    Object o(out);
    o.key("pair");
    out += std::to_string(d.pair);
    o.key("patch_a");
    json_string(out, d.patch_a);
    o.key("patch_b");
    json_string(out, d.patch_b);
    o.key("box");
    out += '[';
    for (size_t i = 0; i < d.box.size(); ++i) {
        if (i) out += ", ";
        out += '[';
        json_number(out, d.box[i].lo);
        out += ", ";
        json_number(out, d.box[i].hi);
        out += ']';
    }
    out += ']';
    o.key("condition");
    json_string(out, d.condition);
    o.key("advice");
    json_string(out, d.advice);
    o.close();
}

std::string fmt(double v, int digits) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

// "[lo,hi]" with 6 significant digits, or as many more as it takes to tell
// lo from hi (a tight box around a tangency point is 1e-9 wide).
std::string side(const Interval& x) {
    int digits = 6;
    while (digits < 17 && x.lo != x.hi && fmt(x.lo, digits) == fmt(x.hi, digits)) ++digits;
    return "[" + fmt(x.lo, digits) + "," + fmt(x.hi, digits) + "]";
}

} // namespace

std::string Diagnostic::to_string() const {
    std::string s = "pair " + std::to_string(pair) + " (" + (patch_a.empty() ? "?" : patch_a) +
                    " x " + (patch_b.empty() ? "?" : patch_b) +
                    "): " + (condition.empty() ? "not certified" : condition) + " in box";
    for (size_t i = 0; i < box.size(); ++i) s += " u" + std::to_string(i) + "=" + side(box[i]);
    if (!advice.empty()) s += ": " + advice;
    // One line: control characters (a newline in a message) become spaces.
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
    return s;
}

std::string report_json(const ObjectResult& r, const std::string& bytes_json) {
    const curve::CurveSet& cs = r.curves;
    const Stats& st = r.stats;
    std::string out;
    Object o(out, true);
    o.key("object");
    json_string(out, r.name);
    o.key("object_index");
    out += std::to_string(r.object);
    o.key("curves");
    json_uint(out, cs.curves.size());
    o.key("param_regions");
    json_uint(out, cs.regions.size());
    o.key("conv_regions");
    json_uint(out, cs.conv.size());
    std::vector<uint32_t> per_curve, per_region;
    for (const curve::Curve& c : cs.curves) per_curve.push_back(c.region_count);
    for (const curve::ParamRegion& p : cs.regions) per_region.push_back(p.conv_count);
    o.key("param_regions_per_curve");
    json_uint_list(out, per_curve);
    o.key("conv_regions_per_param_region");
    json_uint_list(out, per_region);
    o.key("t_cull_s");
    json_number(out, st.t_cull_s);
    o.key("t_param_s");
    json_number(out, st.t_param_s);
    o.key("t_conv_s");
    json_number(out, st.t_conv_s);
    o.key("bytes");
    out += bytes_json.empty() ? std::string("null") : bytes_json;
    // With no samples the mean is undefined (null), not 0.
    const double newton_mean =
        st.newton_samples ? st.newton_iterations_mean : std::numeric_limits<double>::quiet_NaN();
    o.key("newton_iterations_mean");
    json_number(out, newton_mean);
    o.key("stats");
    {
        Object s(out);
        s.key("pairs");
        json_uint(out, st.pairs);
        s.key("pairs_culled");
        json_uint(out, st.pairs_culled);
        s.key("pairs_with_curves");
        json_uint(out, st.pairs_with_curves);
        s.key("boxes_visited");
        json_uint(out, st.boxes_visited);
        s.key("boxes_accepted");
        json_uint(out, st.boxes_accepted);
        s.key("false_boxes");
        json_uint(out, st.false_boxes);
        s.key("max_depth_reached");
        out += std::to_string(st.max_depth_reached);
        s.key("t_cull_s");
        json_number(out, st.t_cull_s);
        s.key("t_param_s");
        json_number(out, st.t_param_s);
        s.key("t_conv_s");
        json_number(out, st.t_conv_s);
        s.key("newton_iterations_mean");
        json_number(out, newton_mean);
        s.key("newton_samples");
        json_uint(out, st.newton_samples);
        s.key("newton_failures");
        json_uint(out, st.newton_failures);
        s.key("verify_samples");
        json_uint(out, st.verify_samples);
        s.key("verify_converged");
        json_uint(out, st.verify_converged);
        s.key("verify_certified");
        json_uint(out, st.verify_certified);
        s.key("verify_max_residual");
        json_number(out, st.verify_max_residual);
        s.close();
    }
    o.key("unresolved");
    out += '[';
    for (size_t i = 0; i < r.unresolved.size(); ++i) {
        if (i) out += ", ";
        json_diagnostic(out, r.unresolved[i]);
    }
    out += ']';
    o.close();
    out += '\n';
    return out;
}

} // namespace shapes::bake
