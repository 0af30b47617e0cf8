// Snapshot tests: every tests/in/*.shape compiles to every target and must
// match tests/out/<target>/<name><ext> byte for byte. With
// SHAPES_UPDATE_GOLDENS=1 the outputs are rewritten instead (the
// `update-goldens` build target). Every GLSL and HLSL output is also compiled
// with glslang in-process and its SPIR-V validated, so a golden is never
// accepted unchecked.
#include "back/spirv/spirv.hpp"
#include "driver/driver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using shapes::back::Stage;
using shapes::driver::Request;
using shapes::driver::Result;
using shapes::driver::SpirvSource;
using shapes::driver::Target;

namespace {

const fs::path kRoot = SHAPES_SOURCE_DIR;

struct Output {
    const char* dir;
    const char* ext;
    Target target;
    Stage stage;
    SpirvSource from;
    const char* dump; // when set, the golden is this dump pass instead of the target
};

const Output kOutputs[] = {
    {"glsl", ".vert", Target::Glsl, Stage::Vertex, SpirvSource::Glsl, nullptr},
    {"hlsl", ".vs.hlsl", Target::Hlsl, Stage::Vertex, SpirvSource::Glsl, nullptr},
    {"spirv", ".vert.spv", Target::Spirv, Stage::Vertex, SpirvSource::Glsl, nullptr},
    {"spirv", ".hlsl.vert.spv", Target::Spirv, Stage::Vertex, SpirvSource::Hlsl, nullptr},
    {"cpp", ".hpp", Target::Cpp, Stage::Vertex, SpirvSource::Glsl, nullptr},
    {"cpp-interval", ".interval.hpp", Target::CppInterval, Stage::Vertex, SpirvSource::Glsl,
     nullptr},
    {"ir", ".ir", Target::Ir, Stage::Vertex, SpirvSource::Glsl, "lower"},
    {"deriv", ".deriv", Target::Ir, Stage::Vertex, SpirvSource::Glsl, "deriv"},
};

std::vector<std::string> inputs() {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(kRoot / "tests" / "in"))
        if (e.path().extension() == ".shape") names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
    return names;
}

std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

bool updating() {
    const char* v = std::getenv("SHAPES_UPDATE_GOLDENS");
    return v && std::string(v) == "1";
}

Request request(const std::string& name, const Output& o) {
    Request rq;
    // Relative path, so goldens do not depend on where the checkout lives.
    rq.input = "tests/in/" + name + ".shape";
    rq.target = o.target;
    rq.stage = o.stage;
    rq.spirv_from = o.from;
    rq.front.stdlib_dir = (kRoot / "stdlib").string();
    if (o.dump) rq.dumps.push_back(o.dump);
    return rq;
}

class Golden : public ::testing::TestWithParam<std::string> {
  protected:
    void SetUp() override { fs::current_path(kRoot); }
};

TEST_P(Golden, EveryTargetMatchesItsSnapshot) {
    const std::string name = GetParam();
    for (const Output& o : kOutputs) {
        SCOPED_TRACE(std::string(o.dir) + "/" + name + o.ext);
        Result r = shapes::driver::compile(request(name, o));
        ASSERT_TRUE(r.ok) << r.diagnostics;
        std::string got = o.dump ? r.dump_text
                          : o.target == Target::Spirv
                              ? std::string(r.binary.begin(), r.binary.end())
                              : r.text;
        ASSERT_FALSE(got.empty());
        const fs::path golden = kRoot / "tests" / "out" / o.dir / (name + o.ext);
        if (updating()) {
            fs::create_directories(golden.parent_path());
            std::ofstream(golden, std::ios::binary) << got;
            continue;
        }
        ASSERT_TRUE(fs::exists(golden))
            << "missing golden " << golden << ": run `cmake --build build --target update-goldens`";
        EXPECT_EQ(read(golden), got)
            << "output differs from " << golden
            << "; if the change is intended, run update-goldens and review the diff";
    }
}

TEST_P(Golden, ShadersCompileAndValidate) {
    const std::string name = GetParam();
    struct Shader {
        Target t;
        Stage s;
        shapes::spirv::Language lang;
    };
    for (Shader sh : {Shader{Target::Glsl, Stage::Vertex, shapes::spirv::Language::Glsl},
                      Shader{Target::Glsl, Stage::Fragment, shapes::spirv::Language::Glsl},
                      Shader{Target::Hlsl, Stage::Vertex, shapes::spirv::Language::Hlsl},
                      Shader{Target::Hlsl, Stage::Fragment, shapes::spirv::Language::Hlsl}}) {
        Output o{"", "", sh.t, sh.s, SpirvSource::Glsl, nullptr};
        Result r = shapes::driver::compile(request(name, o));
        ASSERT_TRUE(r.ok) << r.diagnostics;
        auto stage =
            sh.s == Stage::Vertex ? shapes::spirv::Stage::Vertex : shapes::spirv::Stage::Fragment;
        shapes::spirv::Module m = shapes::spirv::compile(r.text, sh.lang, stage);
        ASSERT_TRUE(m.ok) << m.log << "\n" << r.text;
        EXPECT_EQ(shapes::spirv::validate(m.words), "");
        shapes::spirv::Module opt = shapes::spirv::optimize_size(m.words);
        ASSERT_TRUE(opt.ok) << opt.log;
        EXPECT_EQ(shapes::spirv::validate(opt.words), "");
        EXPECT_LE(opt.words.size(), m.words.size());
    }
}

INSTANTIATE_TEST_SUITE_P(In, Golden, ::testing::ValuesIn(inputs()),
                         [](const auto& info) { return info.param; });

TEST(GoldenSet, CoversEnoughInputs) {
    EXPECT_GE(inputs().size(), 25u);
}

} // namespace

namespace {

std::string without_banner(const std::string& text) {
    // The first comment lines name the source file; the rest must agree.
    std::istringstream in(text);
    std::string line, out;
    bool banner = true;
    while (std::getline(in, line)) {
        if (banner && (line.rfind("//", 0) == 0 || line.rfind("#version", 0) == 0)) continue;
        banner = false;
        out += line + "\n";
    }
    return out;
}

} // namespace

// Leave out what a scene does not need: importing the whole standard library
// or only the sphere must give the same code for every target.
TEST(LeaveOut, SphereCodeDoesNotDependOnWhatIsImported) {
    fs::current_path(kRoot);
    for (const Output& o : kOutputs) {
        if (o.dump) continue;
        SCOPED_TRACE(o.dir);
        Request a = request("sphere", o), b = request("sphere_only_import", o);
        a.module = b.module = "m";
        Result ra = shapes::driver::compile(a), rb = shapes::driver::compile(b);
        ASSERT_TRUE(ra.ok && rb.ok) << ra.diagnostics << rb.diagnostics;
        if (o.target == Target::Spirv) {
            EXPECT_EQ(ra.spirv.after, rb.spirv.after);
            continue;
        }
        EXPECT_EQ(without_banner(ra.text), without_banner(rb.text));
    }
}

// A scene without CSG gets no Jacobian, no second derivatives and no interval code.
TEST(LeaveOut, SceneWithoutCsgHasNoJacobianOrIntervalCode) {
    fs::current_path(kRoot);
    Output cpp{"", "", Target::Cpp, Stage::Vertex, SpirvSource::Glsl, nullptr};
    Output iv{"", "", Target::CppInterval, Stage::Vertex, SpirvSource::Glsl, nullptr};
    Result rc = shapes::driver::compile(request("sphere", cpp));
    Result ri = shapes::driver::compile(request("sphere", iv));
    ASSERT_TRUE(rc.ok && ri.ok) << rc.diagnostics << ri.diagnostics;
    EXPECT_EQ(rc.pairs, 0u);
    EXPECT_EQ(rc.text.find("_d2("), std::string::npos);
    EXPECT_EQ(rc.text.find("_FJ("), std::string::npos);
    EXPECT_EQ(ri.text.find("Interval"), std::string::npos);
    // The same primitive under a CSG operation gets all of it.
    Result dc = shapes::driver::compile(request("difference", cpp));
    Result di = shapes::driver::compile(request("difference", iv));
    ASSERT_TRUE(dc.ok && di.ok) << dc.diagnostics << di.diagnostics;
    EXPECT_GT(dc.pairs, 0u);
    EXPECT_NE(dc.text.find("_FJ("), std::string::npos);
    EXPECT_NE(dc.text.find("_d2("), std::string::npos);
    EXPECT_NE(di.text.find("Interval"), std::string::npos);
}
