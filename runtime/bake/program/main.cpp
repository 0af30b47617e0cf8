// The bake program's main: parses the command line, checks that the model's
// generated code was compiled against the headers the libraries were built
// from, bakes, writes the objects and the report. It does not depend on the
// model, so it is built once with the project (the library shapes_bake_main,
// with the interval flags); `shapesc bake` compiles only the model's units
// (unit.cpp, several at once, each with some patches' kernels and unit 0
// with the tables too) and links them with it.
//
//   bake -o OUT.shobj [--json REPORT.json] [--object NAME] [--quiet]
//        [--code-bytes N --code-what TEXT]
// writes one .shobj per baked object: exactly OUT.shobj when one object is
// baked, else OUT's stem + "." + object + ".shobj" beside it (the report
// likewise); prints a summary on stdout and, unless --quiet, progress on
// stderr. --code-bytes is the size of the object's run-time code as the
// caller counts it (shapesc: the paper's estimate, 6 bytes per kernel
// statement of the HLSL vertex shader and the C++ point code), and
// --code-what says so in words, for the report's bytes; without it, code is
// null.
//
// Exit status (lang-spec/bake.md): 0 every pair certified; 3 some pairs
// unresolved (their diagnostics are printed and in the report), the objects
// were written with the certified curves; 1 an error, nothing trustworthy
// written; 2 bad arguments.

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

#include "../abi.hpp"
#include "generated.hpp"
#include "shapes/bake.hpp"
#include "shapes/interval.hpp"
#include "shapes/shobj.hpp"

// The command that rebuilds the build tree (runtime/bake/CMakeLists.txt
// defines it for this library).
#ifndef SHAPES_BAKE_REBUILD_HINT
#define SHAPES_BAKE_REBUILD_HINT "build the shapesc target of your build folder"
#endif

namespace {

namespace shobj = shapes::shobj;

constexpr int exit_certified = 0, exit_error = 1, exit_usage = 2, exit_unresolved = 3;

struct Args {
    std::string out, json, object;
    bool quiet = false;
    uint64_t verify = 0; // --verify N: certification checked on N sampled parameter values
    // The bake's limits (bake::Options), named by its diagnostics' advice;
    // negative: the library's default.
    long long max_depth = -1, max_boxes = -1, max_conv_depth = -1, max_proof_depth = -1;
    uint64_t conv_refine = 0;
    bool have_conv_refine = false; // --conv-refine N (0 is a value)
    bool wide_starts = false;      // --wide-starts: bake::Options::narrow_starts off
    bool fixed_starts = false;     // --fixed-starts: bake::Options::start_slopes off
    double time_limit = -1;
    bool have_code_bytes = false;
    uint64_t code_bytes = 0;
    std::string code_what;
};

void usage(const char* argv0) {
    std::fprintf(
        stderr,
        "usage: %s -o OUT.shobj [--json REPORT.json] [--object NAME] [--quiet] [--verify N] "
        "[--max-depth N] [--max-boxes N] [--max-conv-depth N] [--max-proof-depth N] "
        "[--conv-refine N] [--wide-starts] [--fixed-starts] [--time-limit S] "
        "[--code-bytes N --code-what TEXT]\n",
        argv0);
}

bool parse_args(int argc, char** argv, Args& a) {
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&](std::string& into) {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "bake: %s needs a value\n", arg.c_str());
                return false;
            }
            into = argv[++i];
            return true;
        };
        // A non-negative whole number (the value of --code-bytes, --verify).
        auto count = [&](const char* what, uint64_t& into) {
            std::string v;
            if (!value(v)) return false;
            char* end = nullptr;
            errno = 0;
            const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
            if (v.empty() || *end || errno || v[0] == '-') {
                std::fprintf(stderr, "bake: %s expects %s, got '%s'\n", arg.c_str(), what,
                             v.c_str());
                return false;
            }
            into = n;
            return true;
        };
        if (arg == "-o") {
            if (!value(a.out)) return false;
        } else if (arg == "--json") {
            if (!value(a.json)) return false;
        } else if (arg == "--object") {
            if (!value(a.object)) return false;
        } else if (arg == "--code-what") {
            if (!value(a.code_what)) return false;
        } else if (arg == "--code-bytes") {
            if (!count("a byte count", a.code_bytes)) return false;
            a.have_code_bytes = true;
        } else if (arg == "--quiet") {
            a.quiet = true;
        } else if (arg == "--max-depth" || arg == "--max-boxes" || arg == "--max-conv-depth" ||
                   arg == "--max-proof-depth" || arg == "--time-limit") {
            std::string v;
            if (!value(v)) return false;
            char* end = nullptr;
            errno = 0;
            const double x = std::strtod(v.c_str(), &end);
            const bool integral = arg != "--time-limit";
            if (v.empty() || *end || errno || !(x > 0) || !std::isfinite(x) ||
                (integral && (x != std::floor(x) || x > 1e12))) {
                std::fprintf(stderr, "bake: %s expects a positive %s, got '%s'\n", arg.c_str(),
                             integral ? "whole number" : "number of seconds", v.c_str());
                return false;
            }
            if (arg == "--max-depth") a.max_depth = (long long)x;
            if (arg == "--max-boxes") a.max_boxes = (long long)x;
            if (arg == "--max-conv-depth") a.max_conv_depth = (long long)x;
            if (arg == "--max-proof-depth") a.max_proof_depth = (long long)x;
            if (arg == "--time-limit") a.time_limit = x;
        } else if (arg == "--verify") {
            if (!count("a sample count", a.verify)) return false;
        } else if (arg == "--wide-starts") {
            a.wide_starts = true;
        } else if (arg == "--fixed-starts") {
            a.fixed_starts = true;
        } else if (arg == "--conv-refine") {
            if (!count("a number of bisection steps", a.conv_refine)) return false;
            a.have_conv_refine = true;
        } else {
            std::fprintf(stderr, "bake: unknown argument '%s'\n", arg.c_str());
            return false;
        }
    }
    if (a.out.empty()) {
        std::fprintf(stderr, "bake: -o OUT.shobj is required\n");
        return false;
    }
    return true;
}

// Where object `name` goes: `path` itself when one object is baked, else
// path's stem + "." + name + its extension, in its folder.
std::string object_path(const std::string& path, const std::string& name, bool several) {
    if (!several) return path;
    const std::filesystem::path p(path);
    return (p.parent_path() / (p.stem().string() + "." + name + p.extension().string())).string();
}

// Progress on stderr. On a terminal: one line, rewritten in place at most 10
// times a second. Elsewhere (a log, a CI job) a rewritten line is noise, and
// a short bake needs no progress at all: a plain line every 10 s, from 10 s
// on, so that a long bake shows it is alive. The bake may call from several
// threads; the mutex keeps lines whole.
class Progress {
  public:
    explicit Progress(bool enabled) : enabled_(enabled), tty_(isatty(STDERR_FILENO)) {}
    void operator()(size_t done, size_t total) {
        if (!enabled_) return;
        std::lock_guard<std::mutex> lock(mutex_);
        const double t = seconds();
        const double every = tty_ ? 0.1 : 10.0;
        if (done < total && t < next_) return;
        if (!tty_ && t < 10.0) return;
        next_ = t + every;
        const double pct = total ? 100.0 * double(done) / double(total) : 100.0;
        std::fprintf(stderr, "%sbake: pair %zu of %zu (%.0f%%), %.1f s%s", tty_ ? "\r" : "", done,
                     total, pct, t, tty_ ? "\033[K" : "\n");
        std::fflush(stderr);
        shown_ = true;
    }
    // Ends the in-place line before other output.
    void finish() {
        std::lock_guard<std::mutex> lock(mutex_);
        if (enabled_ && tty_ && shown_) std::fputc('\n', stderr);
        shown_ = false;
    }

  private:
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }
    bool enabled_, tty_;
    bool shown_ = false;
    double next_ = 0;
    std::mutex mutex_;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

std::string json_escape(const std::string& s) {
    std::string out;
    for (unsigned char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += char(c);
        } else if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
            out += buf;
        } else {
            out += char(c);
        }
    }
    return out;
}

// The report's "bytes": the object's data (its sections, the paper's Table 1
// "data" column), the file's header and table, the code as the caller
// measured it, and total = data + code (the paper's "total"; the file's own
// size is `file`).
std::string bytes_json(const shobj::Footprint& f, const Args& a) {
    std::string s = "{\"data\": " + std::to_string(f.data);
    s += ", \"code\": " + (a.have_code_bytes ? std::to_string(a.code_bytes) : std::string("null"));
    if (a.have_code_bytes) s += ", \"code_counts\": \"" + json_escape(a.code_what) + "\"";
    s += ", \"total\": " +
         (a.have_code_bytes ? std::to_string(f.data + a.code_bytes) : std::string("null"));
    s += ", \"overhead\": " + std::to_string(f.overhead);
    s += ", \"file\": " + std::to_string(f.total);
    s += ", \"sections\": {";
    for (size_t i = 0; i < f.sections.size(); ++i) {
        if (i) s += ", ";
        s += "\"" + json_escape(f.sections[i].name) +
             "\": {\"count\": " + std::to_string(f.sections[i].count) +
             ", \"bytes\": " + std::to_string(f.sections[i].bytes) + "}";
    }
    return s + "}}";
}

bool write_text(const std::string& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << text;
    return bool(f.flush());
}

std::string plural(uint64_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

void print_summary(const shapes::bake::ObjectResult& r, const shobj::Footprint& f, const Args& a,
                   const std::string& shobj_path, const std::string& json_path) {
    const shapes::curve::CurveSet& cs = r.curves;
    const shapes::bake::Stats& st = r.stats;
    std::printf(
        "%s: %s, %s, %s", r.name.c_str(), plural(cs.curves.size(), "curve", "curves").c_str(),
        plural(cs.regions.size(), "parameterization region", "parameterization regions").c_str(),
        plural(cs.conv.size(), "convergence region", "convergence regions").c_str());
    if (!cs.regions.empty())
        std::printf(" (%.2f per parameterization region)",
                    double(cs.conv.size()) / double(cs.regions.size()));
    std::printf("\n  pairs: %zu, %zu culled, %zu with curves; boxes: %llu visited, %llu accepted, "
                "%llu false; depth %d\n",
                st.pairs, st.pairs_culled, st.pairs_with_curves,
                static_cast<unsigned long long>(st.boxes_visited),
                static_cast<unsigned long long>(st.boxes_accepted),
                static_cast<unsigned long long>(st.false_boxes), st.max_depth_reached);
    std::printf("  time: cull %.3f s, parameterization %.3f s, convergence %.3f s\n", st.t_cull_s,
                st.t_param_s, st.t_conv_s);
    if (st.newton_samples)
        std::printf("  Newton: %.2f iterations mean over %llu samples, %llu failures\n",
                    st.newton_iterations_mean, static_cast<unsigned long long>(st.newton_samples),
                    static_cast<unsigned long long>(st.newton_failures));
    std::printf("  bytes: data %llu", static_cast<unsigned long long>(f.data));
    if (a.have_code_bytes)
        std::printf(", code %llu (%s), total %llu", static_cast<unsigned long long>(a.code_bytes),
                    a.code_what.c_str(), static_cast<unsigned long long>(f.data + a.code_bytes));
    std::printf("; file %llu\n", static_cast<unsigned long long>(f.total));
    std::printf("  wrote %s%s%s\n", shobj_path.c_str(), json_path.empty() ? "" : ", ",
                json_path.c_str());
    if (!r.unresolved.empty()) {
        std::printf("  unresolved: %s not certified (the object holds only certified curves):\n",
                    plural(r.unresolved.size(), "part", "parts").c_str());
        for (const shapes::bake::Diagnostic& d : r.unresolved)
            std::printf("    %s\n", d.to_string().c_str());
    }
}

// The model's units, as they added themselves (unit.cpp).
std::vector<shapes::bake::generated::Unit>& unit_list() {
    static std::vector<shapes::bake::generated::Unit> list;
    return list;
}

// Every unit 0..n-1 exactly once, all from the same model.
bool units_complete(const std::vector<shapes::bake::generated::Unit>& units) {
    const int n = units.empty() ? 0 : units[0].count;
    std::vector<int> seen(size_t(n > 0 ? n : 0), 0);
    bool ok = n > 0 && int(units.size()) == n;
    for (const shapes::bake::generated::Unit& u : units) {
        ok = ok && u.count == n && u.index >= 0 && u.index < n &&
             u.code_hash == units[0].code_hash &&
             std::strcmp(u.module_name, units[0].module_name) == 0;
        if (ok) ++seen[size_t(u.index)];
    }
    for (int c : seen) ok = ok && c == 1;
    if (!ok)
        std::fprintf(stderr,
                     "bake: internal error: this bake program was linked with %zu model "
                     "units that do not make one model's set (each of 0..n-1 once, "
                     "from one model): rebuild it with shapesc bake\n",
                     units.size());
    return ok;
}

int run(int argc, char** argv) {
    Args args;
    if (!parse_args(argc, argv, args)) {
        usage(argv[0]);
        return exit_usage;
    }
    namespace generated = shapes::bake::generated;
    std::vector<generated::Unit> units = generated::units();
    if (!units_complete(units)) return exit_error;
    std::sort(units.begin(), units.end(),
              [](const generated::Unit& a, const generated::Unit& b) { return a.index < b.index; });
    for (const generated::Unit& u : units)
        if (shapes::bake::abi::library_fingerprint() != u.fingerprint) {
            std::fprintf(stderr,
                         "bake: the shapes_bake library was built from other versions of "
                         "shapes/bake.hpp or shapes/curve.hpp than the ones the model's code was "
                         "just compiled with (the sources changed since the last build): rebuild "
                         "it (%s) and bake again\n",
                         SHAPES_BAKE_REBUILD_HINT);
            return exit_error;
        }
    if (!shapes::interval_self_test()) {
        std::fprintf(stderr, "bake: internal error: the interval self-test failed: this program "
                             "was not built with -frounding-math -ffp-contract=off, or the "
                             "platform's rounding modes do not work\n");
        return exit_error;
    }

    shapes::bake::Module module;
    module.code_hash = units[0].code_hash;
    module.name = units[0].module_name;
    units[0].fill_tables(module);
    for (const generated::Unit& u : units) u.fill_kernels(module);
    if (const int p = module.kernels.missing(); p >= 0) {
        std::fprintf(stderr,
                     "bake: internal error: no unit of this bake program holds the kernels of "
                     "patch %d (%s): rebuild it with shapesc bake\n",
                     p,
                     size_t(p) < module.patches.size() ? module.patches[size_t(p)].name.c_str()
                                                       : "out of range");
        return exit_error;
    }

    shapes::bake::Options options;
    if (!args.object.empty()) {
        for (size_t i = 0; i < module.objects.size(); ++i)
            if (module.objects[i] == args.object) options.object = int(i);
        if (options.object < 0) {
            std::string names;
            for (const std::string& n : module.objects) names += (names.empty() ? "" : ", ") + n;
            std::fprintf(stderr, "bake: the model has no object '%s' (its objects: %s)\n",
                         args.object.c_str(), names.c_str());
            return exit_error;
        }
        bool has_pairs = false;
        for (const shapes::bake::PairDesc& pd : module.pairs)
            has_pairs |= pd.object == options.object;
        if (!has_pairs) {
            std::fprintf(stderr,
                         "bake: nothing to bake: object '%s' has no CSG operation, so it has no "
                         "intersection curves and needs no .shobj\n",
                         args.object.c_str());
            return exit_error;
        }
    }
    if (args.max_depth > 0) options.max_depth = int(std::min(args.max_depth, 100000LL));
    if (args.max_boxes > 0) options.max_boxes = uint64_t(args.max_boxes);
    if (args.max_conv_depth > 0)
        options.max_conv_depth = int(std::min(args.max_conv_depth, 1000LL));
    if (args.max_proof_depth > 0)
        options.max_proof_depth = int(std::min(args.max_proof_depth, 60LL));
    if (args.have_conv_refine)
        options.conv_refinements = int(std::min<uint64_t>(args.conv_refine, 60));
    if (args.time_limit > 0) options.pair_time_limit_s = args.time_limit;
    if (args.wide_starts) options.narrow_starts = false;
    if (args.fixed_starts) options.start_slopes = false;
    Progress progress(!args.quiet);
    options.progress = [&progress](size_t done, size_t total) { progress(done, total); };

    shapes::bake::Result result = shapes::bake::bake(module, options);
    progress.finish();
    if (result.objects.empty()) {
        std::fprintf(stderr,
                     "bake: internal error: the bake returned no object (the model has "
                     "%zu CSG pairs)\n",
                     module.pairs.size());
        return exit_error;
    }

    const bool several = result.objects.size() > 1;
    bool unresolved = false, refuted = false, untrimmed = false;
    for (shapes::bake::ObjectResult& r : result.objects) {
        std::vector<std::string> verify_failures;
        if (args.verify > 0) {
            const shapes::bake::VerifyReport v =
                shapes::bake::verify(module, r.curves, args.verify);
            r.stats.verify_samples = v.samples;
            r.stats.verify_converged = v.converged;
            r.stats.verify_certified = v.certified;
            r.stats.verify_max_residual = v.max_residual;
            verify_failures = v.failures;
            refuted = refuted || (v.samples > 0 && !v.passed());
        }
        shobj::Object object;
        object.identity.code_hash = module.code_hash;
        object.identity.pair_count = uint32_t(module.pairs.size());
        object.identity.module = module.name;
        object.object_name = r.name;
        object.curves = r.curves;
        // Trimming (classification and static domain triangles) needs every
        // curve: with an unresolved pair the object keeps its curves only.
        shapes::bake::TrimResult trimmed;
        if (r.unresolved.empty()) {
            trimmed = shapes::bake::trim_object(module, r.object, r.curves);
            if (trimmed.diagnostics.empty()) object.trim = trimmed.trim;
        }
        const std::string path = object_path(args.out, r.name, several);
        if (std::optional<shobj::Error> e = shobj::write_file(path, object)) {
            // The writer refuses only an object that breaks the format's
            // invariants (the bake's output) or a file it cannot write.
            std::fprintf(stderr, "bake: %s\n", e->message.c_str());
            return exit_error;
        }
        const shobj::Footprint f = shobj::footprint(shobj::layout(object));
        std::string json_path;
        if (!args.json.empty()) {
            json_path = object_path(args.json, r.name, several);
            if (!write_text(json_path, shapes::bake::report_json(r, bytes_json(f, args)))) {
                std::fprintf(stderr, "bake: %s: cannot write the report: %s\n", json_path.c_str(),
                             std::strerror(errno));
                return exit_error;
            }
        }
        print_summary(r, f, args, path, json_path);
        if (r.unresolved.empty()) {
            const shapes::bake::TrimStats& ts = trimmed.stats;
            if (trimmed.diagnostics.empty())
                std::printf("  trim: %zu patches (%zu whole, %zu trimmed, %zu dropped), %zu spans, "
                            "%zu curve and %zu simple triangles; %zu local and %zu global "
                            "classifications (%zu winding numbers); %.3f s\n",
                            ts.patches, ts.whole, ts.trimmed, ts.dropped, ts.spans,
                            ts.curve_triangles, ts.simple_triangles, ts.local_tests,
                            ts.global_tests, ts.winding_numbers, ts.seconds);
            else {
                std::printf("  trim: not trimmed (the object holds its curves only):\n");
                for (const std::string& d : trimmed.diagnostics) std::printf("    %s\n", d.c_str());
                untrimmed = true;
            }
        }
        if (r.stats.verify_samples > 0 || args.verify > 0) {
            const shapes::bake::Stats& st = r.stats;
            std::printf("  verify: %llu sampled parameter values, %llu converged, %llu certified "
                        "(a unique root proven within 1e-12 of the Newton result); worst |F| "
                        "%.3g of the model size\n",
                        static_cast<unsigned long long>(st.verify_samples),
                        static_cast<unsigned long long>(st.verify_converged),
                        static_cast<unsigned long long>(st.verify_certified),
                        st.verify_max_residual);
            for (const std::string& why : verify_failures)
                std::printf("    FAILED: %s\n", why.c_str());
        }
        unresolved = unresolved || !r.unresolved.empty();
    }
    std::fflush(stdout);
    if (refuted) {
        std::fprintf(stderr, "bake: internal error: sampling refuted the certification (see the "
                             "FAILED lines); this is a defect of the bake, please report it with "
                             "the model\n");
        return exit_error;
    }
    return unresolved || untrimmed ? exit_unresolved : exit_certified;
}

} // namespace

namespace shapes::bake::generated {

bool add_unit(const Unit& unit) {
    unit_list().push_back(unit);
    return true;
}

const std::vector<Unit>& units() {
    return unit_list();
}

} // namespace shapes::bake::generated

int main(int argc, char** argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bake: internal error: %s\n", e.what());
        return exit_error;
    }
}
