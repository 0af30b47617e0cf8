// bake_bench: the bake (lang-spec/bake.md) on every sample, beside the
// paper's Table 1 and the aims of issue 3. Not a timed unit test: it runs
// the whole `shapesc bake FILE -o ... --json ...` command of this build once
// per sample (with a timeout), reads the bake's JSON reports and tabulates
//   - stage times t_cull_s, t_param_s, t_conv_s and their sum (the bake
//     itself, single-threaded), the bake program's and the whole command's
//     wall time (generating and compiling the bake program included);
//   - bytes: data, code, total, file and every section;
//   - curves, regions, conv regions per param region, Newton iterations;
//   - unresolved parts, counted by condition;
//   - histograms of param regions per curve (paper Fig. 11) and conv
//     regions per param region (Fig. 10), as text and as a PNG;
//   - the proof-depth knob (bake::Options::max_proof_depth) through the
//     bench-only drivers bake_knob_<sample> (knob.cpp).
// See bench/bake/README.md for the columns and the measured numbers.
//
//   bake_bench [--markdown FILE] [--png FILE] [--work DIR] [--timeout S]
//              [--only a,b] [--reuse] [--knob-depths 4,8,12] [--knob-samples a,b]
//              [--no-knob] [--knob-only] [--samples DIR] [--shapesc PATH]
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "json.hpp"
#include "plot.hpp"
#include "shapes/bake.hpp"
#include "shapes/shobj.hpp"

extern char** environ;

namespace fs = std::filesystem;
using bake_bench::json::Value;

namespace {

// ------------------------------------------------------------ reference data

// The paper's Table 1 (bytes; "K" is 1000 bytes: speaker 720 + 2K + 6.2K =
// 8.9K) and its figure captions (footprint per object).
struct Paper {
    const char* sample;
    double hlsl, cs, data, total, t_pr, t_conv;
    const char* caption;
};
const Paper paper_rows[] = {
    {"speaker", 720, 2000, 6200, 8900, 3, 76, "Fig. 1: about 8.9 KB"},
    {"wheel0", 432, 960, 6900, 8200, 57, 104, "Fig. 12: 8.2 KB"},
    {"wheel1", 432, 960, 10000, 11400, 63, 148, "Fig. 17: 11.4 KB"},
    {"wheel2", 432, 960, 5600, 7000, 121, 270, "Fig. 13: 7 KB"},
    {"tire", 288, 960, 10700, 11900, 8, 683, "Fig. 16: 11.9 KB"},
};
const Paper* paper_for(const std::string& sample) {
    for (const Paper& p : paper_rows)
        if (sample == p.sample) return &p;
    return nullptr;
}

// Issue 3's aims.
constexpr double aim_bake_s = 0.1;         // the bake itself, per sample, one core
constexpr double aim_command_s = 10.0;     // the whole shapesc bake command
constexpr double aim_conv_per_param = 1.3; // mean conv regions per param region

// ------------------------------------------------------------ small helpers

std::string fmt(double v, int prec) {
    if (!std::isfinite(v)) return "-";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", prec, v);
    return buf;
}
std::string fmt_s(double v) {
    return v < 0 ? "-" : fmt(v, v < 10 ? 3 : 1);
}
std::string fmt_int(double v) {
    if (!std::isfinite(v)) return "-";
    return std::to_string(static_cast<long long>(std::llround(v)));
}
// "ok" when value <= aim, else how many times the aim it is.
std::string vs_aim(double value, double aim) {
    if (!std::isfinite(value) || value < 0) return "-";
    if (value <= aim) return "meets";
    return "misses, " + fmt(value / aim, value / aim < 10 ? 2 : 0) + "x";
}

std::string read_text(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
        if (c == sep) {
            if (!cur.empty()) out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    if (!cur.empty()) out.push_back(cur);
    return out;
}

std::string command_output(const std::string& cmd) {
    std::string out;
    if (FILE* p = popen(cmd.c_str(), "r")) {
        char buf[512];
        while (size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
        pclose(p);
    }
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
}

std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) {
        if (c == '\'')
            out += "'\\''";
        else
            out += c;
    }
    return out + "'";
}

// ------------------------------------------------------------ tables

struct Table {
    std::string title;
    std::vector<std::string> head;
    std::vector<std::vector<std::string>> rows;
    std::string note; // printed under the table
};

void print_text(const Table& t) {
    std::vector<size_t> w(t.head.size(), 0);
    for (size_t c = 0; c < t.head.size(); ++c) w[c] = t.head[c].size();
    for (const auto& r : t.rows)
        for (size_t c = 0; c < r.size() && c < w.size(); ++c) w[c] = std::max(w[c], r[c].size());
    std::printf("\n%s\n", t.title.c_str());
    auto line = [&](const std::vector<std::string>& cells) {
        std::string s;
        for (size_t c = 0; c < w.size(); ++c) {
            const std::string cell = c < cells.size() ? cells[c] : "";
            s += (c ? "  " : "") + cell + std::string(w[c] - cell.size(), ' ');
        }
        while (!s.empty() && s.back() == ' ') s.pop_back();
        std::printf("%s\n", s.c_str());
    };
    line(t.head);
    size_t total = 0;
    for (size_t c = 0; c < w.size(); ++c) total += w[c] + (c ? 2 : 0);
    std::printf("%s\n", std::string(total, '-').c_str());
    for (const auto& r : t.rows) line(r);
    if (!t.note.empty()) std::printf("%s\n", t.note.c_str());
}

std::string markdown(const Table& t) {
    auto cell = [](std::string s) {
        std::string out;
        for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
        return out;
    };
    std::string s = "### " + t.title + "\n\n|";
    for (const auto& h : t.head) s += " " + cell(h) + " |";
    s += "\n|";
    for (size_t c = 0; c < t.head.size(); ++c) s += "---|";
    s += "\n";
    for (const auto& r : t.rows) {
        s += "|";
        for (size_t c = 0; c < t.head.size(); ++c) s += " " + cell(c < r.size() ? r[c] : "") + " |";
        s += "\n";
    }
    if (!t.note.empty()) s += "\n" + t.note + "\n";
    return s + "\n";
}

// ------------------------------------------------------------ running commands

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int sig) {
    g_stop = sig;
}

struct Proc {
    int status = -1; // exit status, or 128 + signal
    bool timed_out = false, interrupted = false, spawn_failed = false;
    double wall_s = 0, cpu_s = 0; // cpu: user + system of the command and its waited-for children
};

// Runs argv with stdout and stderr into `log`, in its own process group, so
// that a timeout (or a Ctrl-C of the bench) can stop the command together
// with the compiler or bake program it started: SIGTERM to the group, then
// SIGKILL 10 s later.
Proc run_command(const std::vector<std::string>& argv, const fs::path& log, double timeout_s) {
    Proc r;
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    pid_t pid = -1;
    const auto t0 = std::chrono::steady_clock::now();
    const int err = posix_spawn(&pid, args[0], &fa, &attr, args.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    if (err != 0) {
        std::fprintf(stderr, "bake_bench: cannot start %s: %s\n", args[0], std::strerror(err));
        r.spawn_failed = true;
        return r;
    }
    auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    int wstatus = 0;
    rusage ru{};
    bool termed = false;
    double term_at = 0;
    while (true) {
        const pid_t w = wait4(pid, &wstatus, WNOHANG, &ru);
        if (w == pid) break;
        if (w < 0 && errno != EINTR) {
            std::fprintf(stderr, "bake_bench: wait4: %s\n", std::strerror(errno));
            return r;
        }
        const double t = elapsed();
        if (!termed && (t > timeout_s || g_stop)) {
            r.timed_out = !g_stop;
            r.interrupted = g_stop != 0;
            kill(-pid, SIGTERM);
            termed = true;
            term_at = t;
        } else if (termed && t > term_at + 10.0) {
            kill(-pid, SIGKILL);
            term_at = 1e300;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    r.wall_s = elapsed();
    r.cpu_s = double(ru.ru_utime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec) +
              double(ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_stime.tv_usec);
    if (WIFEXITED(wstatus))
        r.status = WEXITSTATUS(wstatus);
    else if (WIFSIGNALED(wstatus))
        r.status = 128 + WTERMSIG(wstatus);
    return r;
}

// ------------------------------------------------------------ one sample

struct ObjectReport {
    std::string file; // the report's path
    Value json;
    // From the .shobj beside the report (its links): parameterization
    // regions per whole curve, i.e. per chain of pieces linked across patch
    // edges (an open chain or a closed loop; an unlinked piece is a chain of
    // one). Empty, with shobj_error set, when the object could not be read.
    std::vector<int> regions_per_chain;
    std::string shobj_error;
};

// Follows Curve::prev/next: the pieces from each piece without a prev (open
// chains), then the loops among the rest; per chain, its pieces' regions.
std::vector<int> regions_per_chain(const shapes::curve::CurveSet& cs) {
    const size_t n = cs.curves.size();
    std::vector<bool> seen(n, false);
    std::vector<int> out;
    auto walk = [&](size_t start) {
        int regions = 0;
        for (size_t j = start; j < n && !seen[j]; j = cs.curves[j].next) {
            seen[j] = true;
            regions += int(cs.curves[j].region_count);
            if (cs.curves[j].next == shapes::curve::no_curve) break;
        }
        out.push_back(regions);
    };
    for (size_t i = 0; i < n; ++i)
        if (cs.curves[i].prev == shapes::curve::no_curve) walk(i);
    for (size_t i = 0; i < n; ++i)
        if (!seen[i]) walk(i);
    return out;
}

void read_chains(ObjectReport& o) {
    const std::string shobj = fs::path(o.file).replace_extension(".shobj").string();
    shapes::shobj::Result<shapes::shobj::Loaded> r = shapes::shobj::read_file(shobj);
    if (!r) {
        o.shobj_error = r.error().message;
        return;
    }
    o.regions_per_chain = regions_per_chain(r->object.curves);
}

struct SampleRun {
    std::string name;
    fs::path shape;
    bool have_run = false; // ran now, or read back with --reuse
    bool skipped = false;  // no CSG: nothing to bake
    Proc proc;
    double gen_s = -1, compile_s = -1, program_s = -1; // shapesc's own timing line
    long pairs_done = -1, pairs_total = -1;            // the last progress line, for a timeout
    std::string problem;                               // why there is no report, when there is none
    std::vector<ObjectReport> objects;
};

// shapesc's last line: "shapesc: generate 0.18 s, compile 8.41 s (c++ -O1), bake 39.23 s".
void parse_timing_line(const std::string& log, SampleRun& s) {
    const size_t at = log.rfind("shapesc: generate ");
    if (at == std::string::npos) return;
    const std::string line = log.substr(at, log.find('\n', at) - at);
    std::sscanf(line.c_str(), "shapesc: generate %lf s, compile %lf s", &s.gen_s, &s.compile_s);
    const size_t b = line.rfind(", bake ");
    if (b != std::string::npos) std::sscanf(line.c_str() + b, ", bake %lf s", &s.program_s);
}

// The bake program's last progress line: "bake: pair 735 of 68040 (1%), 581.8 s".
void parse_progress(const std::string& log, SampleRun& s) {
    const size_t at = log.rfind("bake: pair ");
    if (at == std::string::npos) return;
    long done = 0, total = 0;
    if (std::sscanf(log.c_str() + at, "bake: pair %ld of %ld", &done, &total) == 2) {
        s.pairs_done = done;
        s.pairs_total = total;
    }
}

bool is_report_of(const std::string& file, const std::string& stem) {
    if (file == stem + ".json") return true;
    return file.starts_with(stem + ".") && file.ends_with(".json") &&
           file.find(".run.") == std::string::npos;
}

void remove_outputs(const fs::path& work, const std::string& stem) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(work, ec)) {
        const std::string f = e.path().filename().string();
        if (f == stem + ".shobj" || is_report_of(f, stem) ||
            (f.starts_with(stem + ".") && f.ends_with(".shobj")) || f == stem + ".run.txt" ||
            f == stem + ".log")
            fs::remove(e.path(), ec);
    }
}

void read_reports(const fs::path& work, SampleRun& s) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(work, ec))
        if (is_report_of(e.path().filename().string(), s.name)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
        try {
            ObjectReport o;
            o.file = f.string();
            o.json = bake_bench::json::parse(read_text(f));
            read_chains(o);
            s.objects.push_back(std::move(o));
        } catch (const std::exception& e) {
            s.problem += f.string() + ": " + e.what() + "; ";
        }
    }
}

// The bench's own record of a run (for --reuse), beside the reports.
void write_sidecar(const fs::path& work, const SampleRun& s) {
    std::ofstream f(work / (s.name + ".run.txt"));
    f << "status=" << s.proc.status << "\ntimed_out=" << s.proc.timed_out
      << "\nskipped=" << s.skipped << "\nwall_s=" << fmt(s.proc.wall_s, 6)
      << "\ncpu_s=" << fmt(s.proc.cpu_s, 6) << "\ngen_s=" << s.gen_s
      << "\ncompile_s=" << s.compile_s << "\nprogram_s=" << s.program_s
      << "\npairs_done=" << s.pairs_done << "\npairs_total=" << s.pairs_total << "\n";
}

bool read_sidecar(const fs::path& work, SampleRun& s) {
    std::ifstream f(work / (s.name + ".run.txt"));
    if (!f) return false;
    std::string line;
    while (std::getline(f, line)) {
        const size_t eq = line.find('=');
        if (eq == std::string::npos) continue;
        const std::string k = line.substr(0, eq);
        const double v = std::strtod(line.c_str() + eq + 1, nullptr);
        if (k == "status")
            s.proc.status = int(v);
        else if (k == "timed_out")
            s.proc.timed_out = v != 0;
        else if (k == "skipped")
            s.skipped = v != 0;
        else if (k == "wall_s")
            s.proc.wall_s = v;
        else if (k == "cpu_s")
            s.proc.cpu_s = v;
        else if (k == "gen_s")
            s.gen_s = v;
        else if (k == "compile_s")
            s.compile_s = v;
        else if (k == "program_s")
            s.program_s = v;
        else if (k == "pairs_done")
            s.pairs_done = long(v);
        else if (k == "pairs_total")
            s.pairs_total = long(v);
    }
    return true;
}

std::string exit_text(const SampleRun& s) {
    if (s.skipped) return "no CSG";
    if (s.proc.spawn_failed) return "not started";
    if (s.proc.timed_out)
        return s.pairs_total > 0 ? "TIMEOUT at pair " + std::to_string(s.pairs_done) + " of " +
                                       std::to_string(s.pairs_total)
                                 : "TIMEOUT";
    if (s.proc.interrupted) return "interrupted";
    switch (s.proc.status) {
    case 0:
        return "0";
    case 3:
        return "3 (unresolved)";
    default:
        return std::to_string(s.proc.status);
    }
}

void run_sample(const std::string& shapesc, const fs::path& work, double timeout, SampleRun& s) {
    remove_outputs(work, s.name);
    const fs::path log = work / (s.name + ".log");
    std::vector<std::string> argv = {shapesc,
                                     "bake",
                                     s.shape.string(),
                                     "-o",
                                     (work / (s.name + ".shobj")).string(),
                                     "--json",
                                     (work / (s.name + ".json")).string()};
    std::printf("bake_bench: %s: running", s.name.c_str());
    for (const std::string& a : argv) std::printf(" %s", a.c_str());
    std::printf(" (timeout %.0f s, log %s)\n", timeout, log.c_str());
    std::fflush(stdout);
    s.proc = run_command(argv, log, timeout);
    s.have_run = true;
    const std::string text = read_text(log);
    s.skipped = s.proc.status == 1 && text.find("nothing to bake") != std::string::npos;
    parse_timing_line(text, s);
    parse_progress(text, s);
    read_reports(work, s);
    if (s.objects.empty() && !s.skipped) {
        s.problem += "no report written; see " + log.string();
        // The last line of the log says why, usually.
        std::string last = text;
        while (!last.empty() && last.back() == '\n') last.pop_back();
        last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
        if (!last.empty()) s.problem += " (" + last + ")";
    }
    write_sidecar(work, s);
    std::printf("bake_bench: %s: exit %s after %.2f s wall, %.2f s CPU, %zu report(s)\n",
                s.name.c_str(), exit_text(s).c_str(), s.proc.wall_s, s.proc.cpu_s,
                s.objects.size());
    std::fflush(stdout);
}

// ------------------------------------------------------------ report fields

double stage_sum(const Value& r) {
    return r["t_cull_s"].num(NAN) + r["t_param_s"].num(NAN) + r["t_conv_s"].num(NAN);
}

std::vector<int> int_list(const Value& v) {
    std::vector<int> out;
    for (const Value& x : v.array) out.push_back(int(x.num()));
    return out;
}

double mean(const std::vector<int>& v) {
    if (v.empty()) return NAN;
    double s = 0;
    for (int x : v) s += x;
    return s / double(v.size());
}

std::string conditions(const Value& r) {
    std::map<std::string, int> n;
    for (const Value& u : r["unresolved"].array) ++n[u["condition"].string];
    std::string s;
    for (const auto& [c, k] : n) s += (s.empty() ? "" : ", ") + c + " x" + std::to_string(k);
    return s.empty() ? "-" : s;
}

std::string object_label(const SampleRun& s, const ObjectReport& o) {
    const std::string name = o.json["object"].string;
    return name.empty() ? s.name : name;
}

// ------------------------------------------------------------ the tables

Table time_table(const std::vector<SampleRun>& runs) {
    Table t;
    t.title = "Bake time: the bake itself (seconds, one core)";
    t.head = {"sample",       "object",     "exit",         "t_cull",
              "t_param",      "t_conv",     "bake = sum",   "aim <= 0.1 s",
              "bake program", "paper t_pr", "paper t_conv", "paper sum"};
    for (const SampleRun& s : runs) {
        const Paper* p = paper_for(s.name);
        if (s.objects.empty()) {
            t.rows.push_back({s.name, "-", exit_text(s), "-", "-", "-", "-", "-",
                              fmt_s(s.program_s), p ? fmt_int(p->t_pr) : "-",
                              p ? fmt_int(p->t_conv) : "-",
                              p ? fmt_int(p->t_pr + p->t_conv) : "-"});
            continue;
        }
        for (const ObjectReport& o : s.objects) {
            const Value& r = o.json;
            const double sum = stage_sum(r);
            t.rows.push_back(
                {s.name, object_label(s, o), exit_text(s), fmt_s(r["t_cull_s"].num(NAN)),
                 fmt_s(r["t_param_s"].num(NAN)), fmt_s(r["t_conv_s"].num(NAN)), fmt_s(sum),
                 vs_aim(sum, aim_bake_s), fmt_s(s.program_s), p ? fmt_int(p->t_pr) : "-",
                 p ? fmt_int(p->t_conv) : "-", p ? fmt_int(p->t_pr + p->t_conv) : "-"});
        }
    }
    t.note =
        "bake = t_cull_s + t_param_s + t_conv_s from the report (the bake is single-threaded); "
        "bake program = the program's run as shapesc times it (start, self-test, the bake, "
        "the Newton sampling of the report, writing). Paper: Table 1, Pentium Xeon 2.6 GHz.";
    return t;
}

Table command_table(const std::vector<SampleRun>& runs) {
    Table t;
    t.title = "Whole command: shapesc bake FILE -o X.shobj --json X.json (seconds)";
    t.head = {"sample",       "exit", "generate",       "compile (c++ -O1)",
              "bake program", "wall", "CPU (user+sys)", "aim <= 10 s"};
    for (const SampleRun& s : runs) {
        if (s.skipped) {
            t.rows.push_back({s.name, exit_text(s), "-", "-", "-", fmt_s(s.proc.wall_s),
                              fmt_s(s.proc.cpu_s), "-"});
            continue;
        }
        t.rows.push_back(
            {s.name, exit_text(s), fmt_s(s.gen_s), fmt_s(s.compile_s), fmt_s(s.program_s),
             fmt_s(s.proc.wall_s), fmt_s(s.proc.cpu_s),
             s.proc.timed_out ? "misses (timeout)" : vs_aim(s.proc.wall_s, aim_command_s)});
    }
    t.note = "generate, compile, bake program: shapesc's own timing line; wall: measured by "
             "bake_bench around the command; CPU: the command and its children (wait4).";
    return t;
}

Table bytes_table(const std::vector<SampleRun>& runs) {
    Table t;
    t.title = "Footprint (bytes)";
    t.head = {"sample",
              "object",
              "data",
              "code",
              "total",
              "file",
              "paper data",
              "paper HLSL+C#",
              "paper total",
              "paper caption",
              "data / paper data"};
    for (const SampleRun& s : runs) {
        const Paper* p = paper_for(s.name);
        for (const ObjectReport& o : s.objects) {
            const Value& b = o.json["bytes"];
            const double data = b["data"].num(NAN);
            t.rows.push_back({s.name, object_label(s, o), fmt_int(data),
                              fmt_int(b["code"].num(NAN)), fmt_int(b["total"].num(NAN)),
                              fmt_int(b["file"].num(NAN)), p ? fmt_int(p->data) : "-",
                              p ? fmt_int(p->hlsl + p->cs) : "-", p ? fmt_int(p->total) : "-",
                              p ? p->caption : "-", p ? fmt(data / p->data, 2) : "-"});
        }
    }
    t.note = "data: the object's sections (Table 1's data column); code: the paper's estimate, 6 "
             "bytes per statement of the HLSL vertex shader and of the C++ position and "
             "first-derivative kernels (lang-spec/bake.md, Bytes); "
             "total = data + code; file: the .shobj's size. Paper: Table 1 (K = 1000 bytes) and "
             "the figure captions. An object with unresolved parts lacks their regions.";
    return t;
}

Table sections_table(const std::vector<SampleRun>& runs) {
    std::vector<std::string> names;
    for (const SampleRun& s : runs)
        for (const ObjectReport& o : s.objects)
            for (const std::string& k : o.json["bytes"]["sections"].keys)
                if (std::find(names.begin(), names.end(), k) == names.end()) names.push_back(k);
    Table t;
    t.title = "Sections: bytes (elements)";
    t.head = {"sample", "object"};
    for (const std::string& n : names) t.head.push_back(n);
    t.head.push_back("overhead");
    for (const SampleRun& s : runs)
        for (const ObjectReport& o : s.objects) {
            std::vector<std::string> row = {s.name, object_label(s, o)};
            const Value& sec = o.json["bytes"]["sections"];
            for (const std::string& n : names)
                row.push_back(sec.has(n) ? fmt_int(sec[n]["bytes"].num()) + " (" +
                                               fmt_int(sec[n]["count"].num()) + ")"
                                         : "-");
            row.push_back(fmt_int(o.json["bytes"]["overhead"].num(NAN)));
            t.rows.push_back(row);
        }
    t.note = "overhead: the file's header and section table (in file, not in data).";
    return t;
}

Table regions_table(const std::vector<SampleRun>& runs) {
    Table t;
    t.title = "Regions, Newton, unresolved";
    t.head = {"sample",        "object",       "curves (pieces)", "whole curves",
              "param regions", "conv regions", "param / piece",   "param / whole curve",
              "conv / param",  "aim <= 1.3",   "Newton it. mean", "unresolved",
              "conditions"};
    for (const SampleRun& s : runs)
        for (const ObjectReport& o : s.objects) {
            const Value& r = o.json;
            const double pr = r["param_regions"].num(NAN), cr = r["conv_regions"].num(NAN);
            const double ratio = pr > 0 ? cr / pr : NAN;
            t.rows.push_back(
                {s.name, object_label(s, o), fmt_int(r["curves"].num(NAN)),
                 o.shobj_error.empty() ? std::to_string(o.regions_per_chain.size()) : "?",
                 fmt_int(pr), fmt_int(cr), fmt(mean(int_list(r["param_regions_per_curve"])), 2),
                 o.shobj_error.empty() ? fmt(mean(o.regions_per_chain), 2) : "?", fmt(ratio, 2),
                 vs_aim(ratio, aim_conv_per_param), fmt(r["newton_iterations_mean"].num(NAN), 2),
                 std::to_string(r["unresolved"].array.size()), conditions(r)});
        }
    t.note = "curves (pieces): the report's curves, one per CSG pair crossed; whole curves: the "
             "pieces joined by their links across patch edges (read from the .shobj), what the "
             "paper calls an intersection curve; conv / param = conv_regions / param_regions; "
             "Newton it. mean: "
             "newton_iterations_mean (iterations from the stored start points over samples of "
             "every convergence region).";
    return t;
}

// value -> count, per sample and over all
using Counts = std::map<int, long>;

Table histogram_table(const std::vector<SampleRun>& runs,
                      const std::function<std::vector<int>(const ObjectReport&)>& values,
                      const std::string& title, std::vector<std::pair<std::string, Counts>>& per) {
    Counts all;
    per.clear();
    for (const SampleRun& s : runs) {
        if (s.objects.empty()) continue;
        Counts c;
        for (const ObjectReport& o : s.objects)
            for (int v : values(o)) ++c[v], ++all[v];
        per.push_back({s.name, c});
    }
    Table t;
    t.title = title;
    t.head = {"value"};
    for (const auto& [n, c] : per) t.head.push_back(n);
    t.head.push_back("all");
    t.head.push_back("all %");
    long total = 0;
    for (const auto& [v, n] : all) total += n;
    // Every value from 1 to 12 (the PNG's bins), zeros included; above, the values that occur.
    if (!all.empty())
        for (int v = std::min(all.begin()->first, 1); v <= std::min(all.rbegin()->first, 12); ++v)
            all[v] += 0;
    for (const auto& [v, n] : all) {
        std::vector<std::string> row = {std::to_string(v)};
        for (const auto& [name, c] : per) {
            auto it = c.find(v);
            row.push_back(it == c.end() ? "0" : std::to_string(it->second));
        }
        row.push_back(std::to_string(n));
        row.push_back(fmt(100.0 * double(n) / double(total), 1));
        t.rows.push_back(row);
    }
    std::vector<std::string> sum = {"n"};
    for (const auto& [name, c] : per) {
        long k = 0;
        for (const auto& [v, n] : c) k += n;
        sum.push_back(std::to_string(k));
    }
    sum.push_back(std::to_string(total));
    sum.push_back(total ? "100.0" : "-");
    t.rows.push_back(sum);
    per.push_back({"all", all});
    return t;
}

// ------------------------------------------------------------ the knob

struct KnobRow {
    std::string sample, object;
    int depth = 0; // the knob's value (max_proof_depth or conv_refinements)
    Value json;
};

std::map<std::string, std::string> knob_programs() {
    std::map<std::string, std::string> out;
    for (const std::string& item : split(SHAPES_BAKE_BENCH_KNOBS, ',')) {
        const size_t eq = item.find('=');
        if (eq != std::string::npos) out[item.substr(0, eq)] = item.substr(eq + 1);
    }
    return out;
}

// The driver's files of one knob: `marker` ".depth" or ".refine".
std::vector<KnobRow> read_knob(const fs::path& dir, const std::string& sample,
                               const std::string& marker) {
    std::vector<KnobRow> rows;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string f = e.path().filename().string();
        const size_t d = f.rfind(marker);
        if (!f.starts_with(sample + ".") || d == std::string::npos || !f.ends_with(".json"))
            continue;
        KnobRow r;
        r.sample = sample;
        r.depth = std::atoi(f.c_str() + d + marker.size());
        try {
            r.json = bake_bench::json::parse(read_text(e.path()));
        } catch (const std::exception& ex) {
            std::fprintf(stderr, "bake_bench: %s: %s\n", e.path().c_str(), ex.what());
            continue;
        }
        r.object = r.json["object"].string;
        rows.push_back(std::move(r));
    }
    std::sort(rows.begin(), rows.end(), [](const KnobRow& a, const KnobRow& b) {
        return std::tie(a.sample, a.object, a.depth) < std::tie(b.sample, b.object, b.depth);
    });
    return rows;
}

Table knob_table(const std::vector<KnobRow>& rows, int base_depth, const std::string& knob) {
    Table t;
    t.title = "The knob: bake::Options::" + knob + " (bench driver bake_knob_<sample>)";
    t.head = {"sample",
              "object",
              knob,
              "param regions",
              "conv regions",
              "conv / param",
              "data bytes",
              "conv regions bytes",
              "t_param",
              "t_conv",
              "data vs default",
              "t_conv vs default",
              "unresolved"};
    for (const KnobRow& r : rows) {
        const KnobRow* base = nullptr;
        for (const KnobRow& b : rows)
            if (b.sample == r.sample && b.object == r.object && b.depth == base_depth) base = &b;
        const Value& j = r.json;
        const double pr = j["param_regions"].num(NAN), cr = j["conv_regions"].num(NAN);
        const double data = j["bytes"]["data"].num(NAN), tc = j["t_conv_s"].num(NAN);
        std::string dv = "-", tv = "-";
        if (base) {
            dv = fmt(data / base->json["bytes"]["data"].num(NAN), 3);
            tv = fmt(tc / base->json["t_conv_s"].num(NAN), 2);
        }
        t.rows.push_back({r.sample, r.object,
                          std::to_string(r.depth) + (r.depth == base_depth ? " (default)" : ""),
                          fmt_int(pr), fmt_int(cr), fmt(pr > 0 ? cr / pr : NAN, 3), fmt_int(data),
                          fmt_int(j["bytes"]["sections"]["conv regions"]["bytes"].num(NAN)),
                          fmt_s(j["t_param_s"].num(NAN)), fmt_s(tc), dv, tv,
                          std::to_string(j["unresolved"].array.size()) +
                              (j["unresolved"].array.empty() ? "" : " (" + conditions(j) + ")")});
    }
    t.note = "Every other option at its default; ratios against the default " + knob + " (" +
             std::to_string(base_depth) + ") of the same bench run.";
    return t;
}

// ------------------------------------------------------------ the PNG

std::string upper(std::string s) {
    for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

struct PlotColumn {
    std::string what; // the panel titles' text after the sample
    std::vector<std::pair<std::string, Counts>> per;
    bake_bench::plot::Rgb all_colour, sample_colour;
};

std::string write_histogram_png(const fs::path& path, const std::vector<PlotColumn>& columns) {
    using namespace bake_bench::plot;
    const int pw = 600, ph = 300, header = 56;
    const int cols = int(columns.size());
    // "all" first, then the samples.
    std::vector<std::vector<std::pair<std::string, Counts>>> ordered;
    size_t rows = 0;
    for (const PlotColumn& c : columns) {
        auto v = c.per;
        std::stable_partition(v.begin(), v.end(), [](const auto& p) { return p.first == "all"; });
        rows = std::max(rows, v.size());
        ordered.push_back(std::move(v));
    }
    Image img(cols * pw, header + int(rows) * ph);
    img.text(16, 14,
             "BAKE_BENCH: PARAM REGIONS PER CURVE PIECE AND PER WHOLE CURVE (PAPER FIG. 11),",
             {0, 0, 0}, 2);
    img.text(16, 34, "CONV REGIONS PER PARAM REGION (FIG. 10); ALL SAMPLES, THEN EACH SAMPLE",
             {0, 0, 0}, 2);
    auto n_of = [](const Counts& c) {
        long n = 0;
        for (const auto& [v, k] : c) n += k;
        return n;
    };
    for (size_t i = 0; i < rows; ++i) {
        const int y = header + int(i) * ph;
        img.hline(0, cols * pw, y, {200, 200, 200});
        for (int c = 0; c < cols; ++c) {
            if (i >= ordered[size_t(c)].size()) continue;
            const auto& [name, counts] = ordered[size_t(c)][i];
            const PlotColumn& col = columns[size_t(c)];
            Histogram h{upper(name) + ": " + col.what + ", N=" + std::to_string(n_of(counts)),
                        counts};
            bar_chart(img, c * pw, y, pw, ph, h, name == "all" ? col.all_colour : col.sample_colour,
                      12);
        }
    }
    return img.write_png(path.string());
}

// ------------------------------------------------------------ main

struct Args {
    std::string shapesc = SHAPES_BAKE_BENCH_SHAPESC;
    fs::path samples = fs::path(SHAPES_SOURCE_DIR) / "samples";
    fs::path work = "bake_bench_out";
    std::string markdown, png;
    double timeout = 600;
    std::vector<std::string> only, knob_samples;
    std::vector<int> knob_depths = {4, 8, 12, 16};
    bool reuse = false, knob = true, knob_only = false;
};

void usage() {
    std::fprintf(stderr,
                 "usage: bake_bench [--markdown FILE] [--png FILE] [--work DIR] [--timeout S]\n"
                 "                  [--only a,b] [--reuse] [--knob-depths 4,8,12,16]\n"
                 "                  [--knob-samples a,b] [--no-knob] [--knob-only]\n"
                 "                  [--samples DIR] [--shapesc PATH]\n");
}

std::optional<Args> parse_args(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string k = argv[i];
        auto val = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
        const char* v = nullptr;
        if (k == "--reuse")
            a.reuse = true;
        else if (k == "--no-knob")
            a.knob = false;
        else if (k == "--knob-only")
            a.knob_only = true;
        else if (k == "-h" || k == "--help")
            return std::nullopt;
        else if (!(v = val()))
            return std::nullopt;
        else if (k == "--markdown")
            a.markdown = v;
        else if (k == "--png")
            a.png = v;
        else if (k == "--work")
            a.work = v;
        else if (k == "--samples")
            a.samples = v;
        else if (k == "--shapesc")
            a.shapesc = v;
        else if (k == "--timeout")
            a.timeout = std::strtod(v, nullptr);
        else if (k == "--only")
            a.only = split(v, ',');
        else if (k == "--knob-samples")
            a.knob_samples = split(v, ',');
        else if (k == "--knob-depths") {
            a.knob_depths.clear();
            for (const std::string& d : split(v, ','))
                a.knob_depths.push_back(std::atoi(d.c_str()));
        } else
            return std::nullopt;
    }
    if (!(a.timeout > 0)) return std::nullopt;
    return a;
}

std::string machine_text() {
    std::string cpu = "unknown CPU";
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line))
        if (line.starts_with("model name")) {
            cpu = line.substr(line.find(':') + 2);
            break;
        }
    return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " logical CPUs";
}

std::string loadavg() {
    std::string s = read_text("/proc/loadavg");
    return s.substr(0, s.find(' ', s.find(' ', s.find(' ') + 1) + 1));
}

} // namespace

int main(int argc, char** argv) {
    const std::optional<Args> parsed = parse_args(argc, argv);
    if (!parsed) {
        usage();
        return 2;
    }
    const Args& args = *parsed;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::error_code ec;
    fs::create_directories(args.work, ec);
    if (ec) {
        std::fprintf(stderr, "bake_bench: %s: %s\n", args.work.c_str(), ec.message().c_str());
        return 1;
    }

    // Header: what, where, when.
    const std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    const std::string src = SHAPES_SOURCE_DIR;
    const std::string commit =
        command_output("git -C " + shell_quote(src) + " rev-parse --short HEAD 2>/dev/null");
    const std::string dirty = command_output(
        "git -C " + shell_quote(src) +
        " status --porcelain -- runtime compiler stdlib samples 2>/dev/null | wc -l");
    const std::string load_before = loadavg();

    std::vector<SampleRun> runs;
    std::vector<fs::path> shapes;
    for (const auto& e : fs::directory_iterator(args.samples, ec))
        if (e.path().extension() == ".shape") shapes.push_back(e.path());
    // Table 1's order first, then the rest by name.
    auto rank = [](const fs::path& p) {
        const std::string stem = p.stem().string();
        for (size_t i = 0; i < std::size(paper_rows); ++i)
            if (stem == paper_rows[i].sample) return std::make_pair(int(i), stem);
        return std::make_pair(int(std::size(paper_rows)), stem);
    };
    std::sort(shapes.begin(), shapes.end(),
              [&](const fs::path& a, const fs::path& b) { return rank(a) < rank(b); });
    for (const fs::path& p : shapes) {
        const std::string stem = p.stem().string();
        if (!args.only.empty() &&
            std::find(args.only.begin(), args.only.end(), stem) == args.only.end())
            continue;
        SampleRun s;
        s.name = stem;
        s.shape = p;
        runs.push_back(s);
    }
    if (!args.knob_only) {
        for (SampleRun& s : runs) {
            if (g_stop) break;
            if (args.reuse) {
                s.have_run = read_sidecar(args.work, s);
                if (!s.have_run)
                    s.problem = "not run (no " + s.name + ".run.txt in the work folder)";
                if (s.pairs_total < 0) parse_progress(read_text(args.work / (s.name + ".log")), s);
                read_reports(args.work, s);
            } else {
                run_sample(args.shapesc, args.work, args.timeout, s);
            }
        }
    }
    // Samples without CSG have nothing to show.
    std::vector<SampleRun> shown;
    std::vector<std::string> skipped;
    for (const SampleRun& s : runs)
        if (s.skipped)
            skipped.push_back(s.name);
        else if (s.have_run || !s.objects.empty())
            shown.push_back(s);

    // The knobs.
    const int base_depth = shapes::bake::Options{}.max_proof_depth;
    const int base_refine = shapes::bake::Options{}.conv_refinements;
    std::vector<KnobRow> knob_rows, refine_rows;
    std::string knob_note;
    if (args.knob && !g_stop) {
        std::vector<int> depths = args.knob_depths;
        if (std::find(depths.begin(), depths.end(), base_depth) == depths.end())
            depths.push_back(base_depth);
        std::sort(depths.begin(), depths.end());
        std::string dlist;
        for (int d : depths) dlist += (dlist.empty() ? "" : ",") + std::to_string(d);
        const fs::path kdir = args.work / "knob";
        fs::create_directories(kdir, ec);
        for (const auto& [sample, program] : knob_programs()) {
            if (g_stop) break;
            if (!args.knob_samples.empty() &&
                std::find(args.knob_samples.begin(), args.knob_samples.end(), sample) ==
                    args.knob_samples.end())
                continue;
            if (!args.reuse) {
                for (const auto& e : fs::directory_iterator(kdir, ec))
                    if (e.path().filename().string().starts_with(sample + "."))
                        fs::remove(e.path(), ec);
                const fs::path log = kdir / (sample + ".log");
                std::printf(
                    "bake_bench: knob: %s --depths %s --refines 0,1,2,3,4 --out-dir %s (log %s)\n",
                    program.c_str(), dlist.c_str(), kdir.c_str(), log.c_str());
                std::fflush(stdout);
                const Proc p = run_command({program, "--depths", dlist, "--refines", "0,1,2,3,4",
                                            "--out-dir", kdir.string()},
                                           log, args.timeout * double(depths.size() + 5));
                std::printf("bake_bench: knob: %s: exit %d%s after %.1f s\n", sample.c_str(),
                            p.status, p.timed_out ? " (TIMEOUT)" : "", p.wall_s);
                if (p.status != 0 || p.timed_out)
                    knob_note +=
                        sample + ": the knob driver exited with " +
                        (p.timed_out ? std::string("a timeout") : std::to_string(p.status)) + " (" +
                        log.string() + "). ";
            }
            for (KnobRow& r : read_knob(kdir, sample, ".depth")) knob_rows.push_back(std::move(r));
            for (KnobRow& r : read_knob(kdir, sample, ".refine"))
                refine_rows.push_back(std::move(r));
        }
    }

    // Tables.
    std::vector<Table> tables;
    std::vector<std::pair<std::string, Counts>> per_curve, per_chain, per_region;
    if (!shown.empty()) {
        tables = {time_table(shown), command_table(shown), bytes_table(shown),
                  sections_table(shown), regions_table(shown)};
        tables.push_back(histogram_table(
            shown,
            [](const ObjectReport& o) { return int_list(o.json["param_regions_per_curve"]); },
            "Histogram: parameterization regions per curve piece (the report's "
            "param_regions_per_curve)",
            per_curve));
        tables.push_back(histogram_table(
            shown, [](const ObjectReport& o) { return o.regions_per_chain; },
            "Histogram: parameterization regions per whole curve (pieces linked across patch "
            "edges; paper Fig. 11)",
            per_chain));
        tables.push_back(histogram_table(
            shown,
            [](const ObjectReport& o) { return int_list(o.json["conv_regions_per_param_region"]); },
            "Histogram: convergence regions per parameterization region (paper Fig. 10)",
            per_region));
    }
    if (!knob_rows.empty()) {
        tables.push_back(knob_table(knob_rows, base_depth, "max_proof_depth"));
        if (!knob_note.empty()) tables.back().note += " " + knob_note;
    }
    if (!refine_rows.empty()) {
        tables.push_back(knob_table(refine_rows, base_refine, "conv_refinements"));
        if (!knob_note.empty()) tables.back().note += " " + knob_note;
    }

    const std::string load_after = loadavg();
    std::string head =
        "Date " + std::string(date) + "; " + machine_text() + "; load average " + load_before +
        " before, " + load_after + " after; build type " + SHAPES_BAKE_BENCH_BUILD_TYPE +
        " (the bake program: c++ -O1, as shapesc " + "bake builds it); source " +
        (commit.empty() ? "?" : commit) +
        (dirty.empty() || dirty == "0"
             ? ""
             : " with " + dirty + " uncommitted changes in runtime/ compiler/ stdlib/ samples/") +
        "; timeout " + fmt(args.timeout, 0) + " s per sample" +
        (args.reuse ? "; tables from an earlier run's files (--reuse)" : "") + ".";
    if (!skipped.empty()) {
        head += " Skipped (no CSG, nothing to bake):";
        for (const std::string& s : skipped) head += " " + s;
        head += ".";
    }
    std::printf("\n%s\n", head.c_str());
    for (const Table& t : tables) print_text(t);
    for (const SampleRun& s : shown)
        if (!s.problem.empty()) std::printf("\n%s: %s\n", s.name.c_str(), s.problem.c_str());

    int rc = 0;
    if (!args.png.empty()) {
        const std::string e = write_histogram_png(
            args.png, {{"PARAM / PIECE", per_curve, {31, 78, 140}, {90, 140, 200}},
                       {"PARAM / WHOLE CURVE", per_chain, {20, 110, 60}, {90, 180, 120}},
                       {"CONV / PARAM", per_region, {150, 60, 20}, {220, 130, 70}}});
        if (!e.empty()) {
            std::fprintf(stderr, "bake_bench: %s\n", e.c_str());
            rc = 1;
        } else {
            std::printf("\nwrote %s\n", args.png.c_str());
        }
    }
    if (!args.markdown.empty()) {
        std::string md = "# bake_bench\n\n" + head + "\n\n";
        for (const Table& t : tables) md += markdown(t);
        for (const SampleRun& s : shown)
            if (!s.problem.empty()) md += "- " + s.name + ": " + s.problem + "\n";
        if (!args.png.empty()) {
            fs::path rel =
                fs::relative(fs::absolute(args.png), fs::absolute(args.markdown).parent_path(), ec);
            if (ec || rel.empty()) rel = args.png;
            md += "\n![region histograms](" + rel.string() + ")\n";
        }
        md += "\n### Unresolved parts\n\n";
        bool any = false;
        for (const SampleRun& s : shown)
            for (const ObjectReport& o : s.objects)
                for (const Value& u : o.json["unresolved"].array) {
                    any = true;
                    md += "- " + s.name + " pair " + fmt_int(u["pair"].num()) + " (" +
                          u["patch_a"].string + " x " + u["patch_b"].string +
                          "): " + u["condition"].string + "\n";
                }
        if (!any) md += "none\n";
        std::ofstream f(args.markdown, std::ios::binary | std::ios::trunc);
        f << md;
        if (!f.flush()) {
            std::fprintf(stderr, "bake_bench: cannot write %s\n", args.markdown.c_str());
            rc = 1;
        } else {
            std::printf("wrote %s\n", args.markdown.c_str());
        }
    }
    if (g_stop) return 128 + int(g_stop);
    return rc;
}
