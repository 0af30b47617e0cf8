// The `shapesc bake` and `shapesc info` command lines, run as a user runs
// them (the shapesc of this build, as a child process): the real bake on
// small models with known curves, the object and the report it writes, its
// exit statuses (0 certified, 3 unresolved, 1 error), and its refusals.
// These bake for real: they fail if the bake produces no curve for two
// spheres that meet in a circle.
#include <gtest/gtest.h>
#include <optional>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "json.hpp"
#include "shapes/shobj.hpp"

namespace fs = std::filesystem;

namespace {

const std::string shapesc = SHAPESC_PATH;
const fs::path source_dir = SHAPES_SOURCE_DIR;
const fs::path models = source_dir / "tests" / "cli_bake";

std::string quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

struct Outcome {
    int status = -1;
    std::string out, err;
};

// A fresh folder per test, removed after it.
class CliBake : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("shapes_cli_bake_" + std::to_string(::getpid()) + "_" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override {
        if (!HasFailure()) fs::remove_all(dir_);
    }
    // Runs shapesc with these arguments (and an environment prefix).
    Outcome shapes(const std::vector<std::string>& args, const std::string& env = "") {
        std::string cmd = env + " " + quote(shapesc);
        for (const std::string& a : args) cmd += " " + quote(a);
        const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
        cmd += " > " + quote(out.string()) + " 2> " + quote(err.string());
        Outcome r;
        const int rc = std::system(cmd.c_str());
        r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
        r.out = slurp(out);
        r.err = slurp(err);
        return r;
    }
    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    // Bakes two_objects.shape's "bitten" to bitten.shobj and bitten.json
    // with these extra options, expecting 20000 of 20000 verify samples
    // certified; the object read back (empty when it cannot be).
    std::optional<shapes::shobj::Loaded> bake_bitten(const std::vector<std::string>& extra) {
        return bake_certified("two_objects.shape", "bitten", extra);
    }
    // The same for any test model's object (empty: the file's only one),
    // to NAME.shobj and NAME.json.
    std::optional<shapes::shobj::Loaded> bake_certified(const std::string& model,
                                                        const std::string& object,
                                                        const std::vector<std::string>& extra) {
        const std::string name = object.empty() ? "baked" : object;
        std::vector<std::string> args{
            "bake",   (models / model).string(), "-o",       path(name + ".shobj"),
            "--json", path(name + ".json"),      "--verify", "20000",
            "--quiet"};
        if (!object.empty()) args.insert(args.end(), {"--object", object});
        args.insert(args.end(), extra.begin(), extra.end());
        Outcome r = shapes(args);
        EXPECT_EQ(r.status, 0) << r.out << r.err;
        EXPECT_NE(r.out.find("20000 converged, 20000 certified"), std::string::npos) << r.out;
        shapes::shobj::Result<shapes::shobj::Loaded> loaded =
            shapes::shobj::read_file(path(name + ".shobj"));
        EXPECT_TRUE(loaded) << loaded.error().to_string();
        if (!loaded) return std::nullopt;
        return *loaded;
    }

    fs::path dir_;
};

std::unique_ptr<shapes::test::json::Value> parse_report(const std::string& path) {
    const std::string text = slurp(path);
    shapes::test::json::Parser p(text);
    auto v = p.parse();
    EXPECT_TRUE(v) << path << ": " << p.error() << "\n" << text;
    return v;
}

// The keys the report must have, and their agreement with the object.
void check_report(const shapes::test::json::Value& j, const shapes::shobj::Object& obj,
                  const std::string& object_name) {
    using K = shapes::test::json::Value;
    for (const char* key : {"object", "curves", "param_regions_per_curve",
                            "conv_regions_per_param_region", "t_cull_s", "t_param_s", "t_conv_s",
                            "bytes", "newton_iterations_mean", "stats", "unresolved"})
        ASSERT_TRUE(j.has(key)) << key;
    EXPECT_EQ(j["object"].string, object_name);
    const auto& cs = obj.curves;
    EXPECT_EQ(j["curves"].number, double(cs.curves.size()));
    ASSERT_EQ(j["param_regions_per_curve"].kind, K::Array);
    ASSERT_EQ(j["param_regions_per_curve"].array.size(), cs.curves.size());
    double regions = 0, conv = 0;
    for (const K& v : j["param_regions_per_curve"].array) regions += v.number;
    ASSERT_EQ(j["conv_regions_per_param_region"].array.size(), cs.regions.size());
    for (const K& v : j["conv_regions_per_param_region"].array) conv += v.number;
    EXPECT_EQ(regions, double(cs.regions.size()));
    EXPECT_EQ(conv, double(cs.conv.size()));
    for (const char* t : {"t_cull_s", "t_param_s", "t_conv_s"}) {
        ASSERT_EQ(j[t].kind, K::Number) << t;
        EXPECT_GE(j[t].number, 0.0) << t;
    }
    const K& bytes = j["bytes"];
    for (const char* key : {"data", "code", "total", "sections"})
        ASSERT_TRUE(bytes.has(key)) << key;
    const shapes::shobj::Footprint f = shapes::shobj::footprint(shapes::shobj::layout(obj));
    EXPECT_EQ(bytes["data"].number, double(f.data));
    ASSERT_EQ(bytes["code"].kind, K::Number);
    EXPECT_GT(bytes["code"].number, 0.0);
    EXPECT_EQ(bytes["total"].number, bytes["data"].number + bytes["code"].number);
    ASSERT_TRUE(bytes["sections"].has("conv regions"));
    EXPECT_EQ(bytes["sections"]["conv regions"]["count"].number, double(cs.conv.size()));
    for (const char* key :
         {"pairs", "pairs_culled", "pairs_with_curves", "boxes_visited", "boxes_accepted",
          "false_boxes", "max_depth_reached", "newton_samples", "newton_failures"})
        EXPECT_TRUE(j["stats"].has(key)) << key;
    EXPECT_EQ(j["unresolved"].kind, K::Array);
}

TEST_F(CliBake, TwoSpheresMeetInOneClosedCurve) {
    const std::string obj = path("spheres.shobj"), report = path("spheres.json");
    const std::string model = (source_dir / "tests/curve/two_spheres.shape").string();
    Outcome r = shapes({"bake", model, "-o", obj, "--json", report, "--keep-build", path("build")});
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("spheres: 1 curve,"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("wrote " + obj + ", " + report), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("unresolved"), std::string::npos) << r.out;

    shapes::shobj::Result<shapes::shobj::Loaded> loaded = shapes::shobj::read_file(obj);
    ASSERT_TRUE(loaded) << loaded.error().to_string();
    const shapes::shobj::Object& o = loaded->object;
    // The spheres meet in one circle, which crosses the seam of neither: one
    // closed piece of the model's only CSG pair.
    ASSERT_EQ(o.curves.curves.size(), 1u);
    EXPECT_TRUE(o.curves.curves[0].closed);
    EXPECT_GE(o.curves.regions.size(), 1u);
    EXPECT_GE(o.curves.conv.size(), o.curves.regions.size());
    EXPECT_EQ(o.identity.module, "two_spheres");
    EXPECT_EQ(o.identity.pair_count, 1u);
    EXPECT_EQ(o.object_name, "spheres");
    // The identity is that of the code `shapesc compile --target cpp` writes.
    const std::string header = path("two_spheres.hpp");
    ASSERT_EQ(shapes({"compile", model, "--target", "cpp", "-o", header}).status, 0);
    EXPECT_EQ(o.identity.code_hash, shapes::shobj::code_hash(slurp(header)));

    auto j = parse_report(report);
    ASSERT_TRUE(j);
    check_report(*j, o, "spheres");
    EXPECT_TRUE((*j)["unresolved"].array.empty());
    EXPECT_EQ((*j)["stats"]["pairs"].number, 1.0);

    // The kept build folder has what it takes to rebuild the program.
    for (const char* f : {"two_spheres.hpp", "two_spheres.interval.hpp", "two_spheres.bake",
                          "compile.sh", "compile.log"})
        EXPECT_TRUE(fs::exists(dir_ / "build" / f)) << f;

    Outcome info = shapes({"info", obj});
    ASSERT_EQ(info.status, 0) << info.err;
    for (const char* s : {"object spheres\n", "module two_spheres", "1 CSG pairs", "conv regions",
                          "curves: 1 (1 closed)"})
        EXPECT_NE(info.out.find(s), std::string::npos) << s << "\n" << info.out;
    // Format 2.2 with trimmed domains (both spheres are cut by the curve),
    // else 2.1 exactly when the object has start slopes (a 2.0 reader can
    // then still read every file without them).
    const bool slopes = info.out.find("start slopes") != std::string::npos;
    const bool trimmed = info.out.find("trim patches") != std::string::npos;
    EXPECT_TRUE(trimmed) << info.out;
    EXPECT_NE(info.out.find(trimmed  ? "format 2.2"
                            : slopes ? "format 2.1"
                                     : "format 2.0"),
              std::string::npos)
        << info.out;
}

// The bake program compiled as three units (each with some patches'
// kernels) bakes the same object, byte for byte, as one unit; a program
// linked without one of its units refuses to run instead of baking with
// kernels missing.
TEST_F(CliBake, UnitsSplitTheProgramAndChangeNothing) {
    const std::string model = (models / "groove.shape").string();
    Outcome one = shapes({"bake", model, "-o", path("one.shobj"), "--units", "1", "--quiet"});
    ASSERT_EQ(one.status, 0) << one.out << one.err;
    EXPECT_NE(one.out.find("one unit, then the link"), std::string::npos) << one.out;
    Outcome three = shapes({"bake", model, "-o", path("three.shobj"), "--units", "3", "--quiet",
                            "--keep-build", path("build")});
    ASSERT_EQ(three.status, 0) << three.out << three.err;
    EXPECT_NE(three.out.find("3 units at once"), std::string::npos) << three.out;
    const std::string bytes = slurp(path("one.shobj"));
    ASSERT_FALSE(bytes.empty());
    EXPECT_EQ(bytes, slurp(path("three.shobj")));
    // Each unit got patches: no unit holds all of them.
    const std::string units = slurp(dir_ / "build" / "units.hpp");
    for (const char* u : {"0", "1", "2"})
        EXPECT_NE(units.find(std::string(" ") + u + ","), std::string::npos) << u << "\n" << units;

    // Relink without unit 2, as compile.sh's last line does with it.
    const std::string script = slurp(dir_ / "build" / "compile.sh");
    const size_t last = script.rfind('\n', script.size() - 2);
    ASSERT_NE(last, std::string::npos);
    std::string link = script.substr(last + 1);
    const std::string unit2 = quote((dir_ / "build" / "unit2.o").string()) + " ";
    const size_t at = link.find(unit2);
    ASSERT_NE(at, std::string::npos) << link;
    link.erase(at, unit2.size());
    const std::string program = (dir_ / "build" / "groove.bake").string();
    ASSERT_EQ(std::system(link.c_str()), 0) << link;
    const std::string err = path("missing.txt");
    const int rc = std::system((quote(program) + " -o " + quote(path("missing.shobj")) +
                                " --quiet > /dev/null 2> " + quote(err))
                                   .c_str());
    EXPECT_EQ(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, 1);
    EXPECT_NE(slurp(err).find("model units that do not make one model's set"), std::string::npos)
        << slurp(err);
    EXPECT_FALSE(fs::exists(path("missing.shobj")));
}

TEST_F(CliBake, TangentSurfacesAreUnresolvedWithExitStatus3) {
    const std::string obj = path("tangent.shobj"), report = path("tangent.json");
    Outcome r = shapes(
        {"bake", (models / "tangent.shape").string(), "-o", obj, "--json", report, "--quiet"});
    ASSERT_EQ(r.status, 3) << r.out << r.err;
    // Progress is off with --quiet, and nothing else goes to stderr.
    EXPECT_EQ(r.err, "");
    // Each unresolved part is one line: pair, patches, condition, box, advice.
    const std::regex line(
        R"(\n    pair \d+ \(tangent_\d+ x tangent_\d+\): tangency in box )"
        R"(u0=\[[-0-9.e]+,[-0-9.e]+\] u1=\[[^\]]+\] u2=\[[^\]]+\] u3=\[[^\]]+\]: )"
        R"([^\n]*move or resize one operand)");
    EXPECT_TRUE(std::regex_search(r.out, line)) << r.out;

    shapes::shobj::Result<shapes::shobj::Loaded> loaded = shapes::shobj::read_file(obj);
    ASSERT_TRUE(loaded) << loaded.error().to_string();
    auto j = parse_report(report);
    ASSERT_TRUE(j);
    check_report(*j, loaded->object, "tangent");
    const auto& unresolved = (*j)["unresolved"].array;
    ASSERT_FALSE(unresolved.empty());
    bool tangency = false;
    for (const auto& d : unresolved) {
        for (const char* key : {"pair", "patch_a", "patch_b", "box", "condition", "advice"})
            ASSERT_TRUE(d.has(key)) << key;
        ASSERT_EQ(d["box"].array.size(), 4u);
        for (const auto& side : d["box"].array) {
            ASSERT_EQ(side.array.size(), 2u);
            EXPECT_LE(side[0].number, side[1].number);
        }
        EXPECT_FALSE(d["advice"].string.empty());
        tangency = tangency || d["condition"].string == "tangency";
    }
    EXPECT_TRUE(tangency);
}

// Curves that meet (three surfaces through one point) are certified but not
// trimmed: the object keeps its curves, the diagnostic names the patch, the
// two partners and the domain point, and the exit status is 3.
TEST_F(CliBake, CurvesThatMeetAreNotTrimmed) {
    const std::string obj = path("three.shobj");
    Outcome r = shapes({"bake", (models / "three_solids.shape").string(), "-o", obj, "--quiet"});
    ASSERT_EQ(r.status, 3) << r.out << r.err;
    EXPECT_EQ(r.out.find("unresolved"), std::string::npos) << "every curve certified\n" << r.out;
    const std::regex line(R"(trim: on patch ball_\d+ the intersection curves with ball_\d+ and )"
                          R"(with ball_\d+ meet or come too close near \([-0-9.e]+, [-0-9.e]+\))");
    EXPECT_TRUE(std::regex_search(r.out, line)) << r.out;
    shapes::shobj::Result<shapes::shobj::Loaded> loaded = shapes::shobj::read_file(obj);
    ASSERT_TRUE(loaded) << loaded.error().to_string();
    EXPECT_FALSE(loaded->object.curves.curves.empty());
    EXPECT_TRUE(loaded->object.trim.empty());
}

// A solid whose normals point inward (a clockwise profile) cannot be
// classified: refused with its volume and the fix.
TEST_F(CliBake, InwardSolidIsNotTrimmed) {
    const std::string obj = path("inward.shobj");
    Outcome r = shapes({"bake", (models / "inward.shape").string(), "-o", obj, "--quiet"});
    ASSERT_EQ(r.status, 3) << r.out << r.err;
    EXPECT_NE(r.out.find("has volume -"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("reverse_profile"), std::string::npos) << r.out;
}

// --conv-refine reaches the bake: on groove.shape (wheel2's groove in small)
// with --fixed-starts, where its two circles' provable convergence lengths
// vary along them, no refinement stores more convergence regions than the
// default (16 against 14 when this was written; two_objects' "bitten",
// which showed 17 against 12 before the proof's column scaling, now needs 6
// either way; with start slopes, the default, the groove needs one region
// per circle either way), and both are certified on every sampled
// parameter value. Out of range is refused.
TEST_F(CliBake, ConvRefineTradesRegionsForBakeTime) {
    const std::string model = (models / "two_objects.shape").string();
    auto conv_regions = [&](const std::vector<std::string>& extra) -> size_t {
        std::vector<std::string> args{"--fixed-starts"};
        args.insert(args.end(), extra.begin(), extra.end());
        const std::optional<shapes::shobj::Loaded> loaded =
            bake_certified("groove.shape", "", args);
        return loaded ? loaded->object.curves.conv.size() : 0;
    };
    const size_t none = conv_regions({"--conv-refine", "0"});
    const size_t standard = conv_regions({});
    EXPECT_GT(none, standard);
    EXPECT_GT(standard, 0u);
    Outcome r = shapes({"bake", model, "-o", path("x.shobj"), "--conv-refine", "17"});
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("--conv-refine"), std::string::npos) << r.err;
}

TEST_F(CliBake, WideStartsTradeBytesForNewtonIterations) {
    // Start points in binary32 (the default) or in double precision
    // (--wide-starts): the same regions, certified either way; the double
    // ones take 28 more bytes each and save Newton iterations.
    struct Baked {
        size_t conv = 0, wide = 0;
        uint64_t bytes = 0;
        double newton = 0;
    };
    auto bake = [&](const std::vector<std::string>& extra) {
        Baked b;
        const std::optional<shapes::shobj::Loaded> loaded = bake_bitten(extra);
        if (!loaded) return b;
        b.conv = loaded->object.curves.conv.size();
        for (const shapes::shobj::SectionInfo& s : loaded->sections)
            if (s.kind == uint32_t(shapes::shobj::SectionKind::wide_starts)) b.wide = s.count;
        b.bytes = loaded->file_size;
        auto j = parse_report(path("bitten.json"));
        EXPECT_TRUE(j);
        if (j) b.newton = (*j)["newton_iterations_mean"].number;
        return b;
    };
    const Baked narrow = bake({}), wide = bake({"--wide-starts"});
    ASSERT_GT(narrow.conv, 0u);
    EXPECT_EQ(narrow.conv, wide.conv);
    EXPECT_EQ(narrow.wide, 0u);
    EXPECT_EQ(wide.wide, wide.conv);
    EXPECT_EQ(wide.bytes, narrow.bytes + 28 * wide.conv);
    EXPECT_LT(wide.newton, narrow.newton);
}

TEST_F(CliBake, SeveralObjectsGetOneFileEach) {
    const std::string model = (models / "two_objects.shape").string();
    Outcome r = shapes({"bake", model, "-o", path("two.shobj"), "--json", path("two.json"),
                        "--quiet", "-D", "gap=0.85"});
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    // -D reaches the model: the objects are those of the code compiled with it.
    ASSERT_EQ(
        shapes({"compile", model, "--target", "cpp", "-D", "gap=0.85", "-o", path("d.hpp")}).status,
        0);
    ASSERT_EQ(shapes({"compile", model, "--target", "cpp", "-o", path("plain.hpp")}).status, 0);
    const uint64_t with_d = shapes::shobj::code_hash(slurp(path("d.hpp")));
    EXPECT_NE(with_d, shapes::shobj::code_hash(slurp(path("plain.hpp"))));
    EXPECT_FALSE(fs::exists(path("two.shobj")));
    for (const char* name : {"lens", "bitten"}) {
        const std::string obj = path(std::string("two.") + name + ".shobj");
        shapes::shobj::Result<shapes::shobj::Loaded> loaded = shapes::shobj::read_file(obj);
        ASSERT_TRUE(loaded) << loaded.error().to_string();
        EXPECT_EQ(loaded->object.object_name, name);
        EXPECT_EQ(loaded->object.identity.code_hash, with_d);
        EXPECT_GE(loaded->object.curves.curves.size(), 1u) << name;
        auto j = parse_report(path(std::string("two.") + name + ".json"));
        ASSERT_TRUE(j);
        check_report(*j, loaded->object, name);
    }

    // --object picks one, written exactly where -o says.
    r = shapes({"bake", model, "-o", path("bitten.shobj"), "--object", "bitten", "--quiet"});
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    shapes::shobj::Result<shapes::shobj::Loaded> one =
        shapes::shobj::read_file(path("bitten.shobj"));
    ASSERT_TRUE(one) << one.error().to_string();
    EXPECT_EQ(one->object.object_name, "bitten");
}

TEST_F(CliBake, UnknownObjectRefusedAndTemporaryFolderRemoved) {
    fs::create_directories(dir_ / "tmp");
    Outcome r = shapes({"bake", (source_dir / "tests/curve/two_spheres.shape").string(), "-o",
                        path("x.shobj"), "--object", "nope"},
                       "TMPDIR=" + quote(path("tmp")));
    EXPECT_EQ(r.status, 1) << r.out << r.err;
    EXPECT_NE(r.err.find("has no object 'nope' (its objects: spheres)"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(path("x.shobj")));
    // The build folder was made under TMPDIR and removed.
    EXPECT_TRUE(fs::is_empty(dir_ / "tmp"));
}

TEST_F(CliBake, SyntaxErrorIsReportedWithItsPosition) {
    Outcome r = shapes({"bake", (models / "syntax_error.shape").string(), "-o", path("x.shobj"),
                        "--keep-build", path("build")});
    EXPECT_EQ(r.status, 1);
    EXPECT_TRUE(
        std::regex_search(r.err, std::regex(R"(syntax_error\.shape:4:15: error\[E\d{4}\]: )")))
        << r.err;
    EXPECT_FALSE(fs::exists(path("x.shobj")));
    EXPECT_FALSE(fs::exists(dir_ / "build")); // nothing was built
}

TEST_F(CliBake, UnknownDefineIsAModelError) {
    Outcome r = shapes(
        {"bake", (models / "two_objects.shape").string(), "-o", path("x.shobj"), "-D", "nope=1"});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("error[E0306]: -D nope: there is no param of that name"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(path("x.shobj")));
}

TEST_F(CliBake, ModelWithoutCsgHasNothingToBake) {
    Outcome r =
        shapes({"bake", (source_dir / "tests/in/sphere.shape").string(), "-o", path("x.shobj")});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("nothing to bake: the model has no CSG operation"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(path("x.shobj")));
}

TEST_F(CliBake, OutputFolderMustExist) {
    Outcome r = shapes({"bake", (source_dir / "tests/curve/two_spheres.shape").string(), "-o",
                        path("missing/x.shobj")});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("the folder '" + path("missing") + "' does not exist"), std::string::npos)
        << r.err;
    r = shapes({"bake", (source_dir / "tests/curve/two_spheres.shape").string(), "-o",
                path("x.shobj"), "--json", path("missing/x.json")});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("cannot write the report"), std::string::npos) << r.err;
    r = shapes({"bake", (source_dir / "tests/curve/two_spheres.shape").string(), "-o",
                path("x.shobj"), "--json", path("./x.shobj")});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("-o and --json name the same file"), std::string::npos) << r.err;
}

TEST_F(CliBake, InfoRefusesWhatIsNotAnObject) {
    // A model is not an object.
    Outcome r = shapes({"info", (models / "tangent.shape").string()});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("tangent.shape: not a .shobj file"), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
    // Nor is a missing file, or a truncated object.
    r = shapes({"info", path("missing.shobj")});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("missing.shobj: cannot open"), std::string::npos) << r.err;

    shapes::shobj::Object o;
    o.identity = {1, 0, "m"};
    ASSERT_FALSE(shapes::shobj::write_file(path("good.shobj"), o));
    std::string bytes = slurp(path("good.shobj"));
    EXPECT_EQ(shapes({"info", path("good.shobj")}).status, 0);
    std::ofstream(path("cut.shobj"), std::ios::binary) << bytes.substr(0, bytes.size() - 1);
    r = shapes({"info", path("cut.shobj")});
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("cut.shobj: truncated"), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
}

} // namespace
