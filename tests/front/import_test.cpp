// Modules: the search rules, selective imports, private names, load-once,
// cycles and conflicts, on files written to a fresh temporary folder.
#include "test_util.hpp"

#include <filesystem>
#include <fstream>
#include <random>

namespace fs = std::filesystem;
using namespace shapes;
using namespace shapes::front;
using namespace shapes::front::test;

namespace {

class Imports : public testing::Test {
  protected:
    void SetUp() override {
        std::random_device rd;
        root_ = fs::temp_directory_path() / ("shapes_import_test_" + std::to_string(rd()));
        fs::create_directories(root_);
        options_.stdlib_dir = (root_ / "stdlib").string();
        write("stdlib/std.shape", "import std.prims;\nimport std.axes;\n");
        write("stdlib/std/axes.shape", "const UP = (0, 0, 1);\n");
        write("stdlib/std/prims.shape",
              "import std.axes;\n"
              "const _unit = 1;\n"
              "fn radius_of(r: float) -> float { r * _unit }\n"
              "fn quad(r: float) -> patch {\n"
              "    patch(u in [0, radius_of(r)], v in [0, 1]) { position: (u, v, 0) }\n"
              "}\n"
              "object demo = solid(quad(1));\n");
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(root_, ec);
    }
    void write(const std::string& rel, const std::string& text) {
        fs::path p = root_ / rel;
        fs::create_directories(p.parent_path());
        std::ofstream(p) << text;
    }
    // Compiles the file `rel` under the temporary folder.
    void compile_at(Compiled& c, const std::string& rel) {
        c.ok = compile_file((root_ / rel).string(), options_, c.scene, c.diags);
    }
    fs::path root_;
    Options options_;
};

TEST_F(Imports, WholeStdlibAndSubmodules) {
    write("a.shape", "import std;\nobject o = solid(quad(UP.z * 2));\n");
    Compiled c;
    compile_at(c, "a.shape");
    ASSERT_TRUE(c.ok) << c.diags.render();
    // The stdlib's own object is not compiled: imported files give names only.
    ASSERT_EQ(c.scene.objects.size(), 1u);
    EXPECT_EQ(c.scene.patches[0].u.hi, 2.0);
    write("b.shape", "import std.axes;\nobject o = solid(quad(1));\n");
    Compiled d;
    compile_at(d, "b.shape");
    EXPECT_EQ(d.codes(), std::vector<std::string>{"E0301"});
}

TEST_F(Imports, SelectiveImportBringsOnlyTheListedNames) {
    write("a.shape", "import std.prims (quad);\nobject o = solid(quad(3));\n");
    Compiled c;
    compile_at(c, "a.shape");
    ASSERT_TRUE(c.ok) << c.diags.render(); // quad still uses radius_of and _unit
    EXPECT_EQ(c.scene.patches[0].u.hi, 3.0);
    write("b.shape", "import std.prims (quad);\nconst r = radius_of(1);\n");
    Compiled d;
    compile_at(d, "b.shape");
    EXPECT_EQ(d.codes(), std::vector<std::string>{"E0301"});
    write("c.shape", "import std.prims (quad, _unit, qaud);\n");
    Compiled e;
    compile_at(e, "c.shape");
    EXPECT_EQ(e.codes(), (std::vector<std::string>{"E0307", "E0307"}));
    EXPECT_NE(e.diags.render().find("did you mean 'quad'"), std::string::npos);
}

TEST_F(Imports, FilePathsAreRelativeToTheImporterThenIncludeDirs) {
    write("parts/gear.shape", "import \"teeth/tooth.shape\";\nconst gear = tooth * 2;\n");
    write("parts/teeth/tooth.shape", "const tooth = 21;\n");
    write("lib/extra.shape", "const extra = 100;\n");
    write("lib/mylib/shapes.shape", "const dotted = 1000;\n");
    write("model/main.shape",
          "import \"../parts/gear.shape\";\n"
          "import \"extra.shape\";\n"
          "import mylib.shapes;\n"
          "object o = solid(patch(u in [0, gear + extra + dotted], v in [0, 1]) "
          "{ position: (u, v, 0) });\n");
    Compiled without;
    compile_at(without, "model/main.shape");
    EXPECT_EQ(without.codes(), (std::vector<std::string>{"E0303", "E0303"}))
        << without.diags.render();
    options_.include_dirs = {(root_ / "nowhere").string(), (root_ / "lib").string()};
    Compiled c;
    compile_at(c, "model/main.shape");
    ASSERT_TRUE(c.ok) << c.diags.render();
    EXPECT_EQ(c.scene.patches[0].u.hi, 1142.0);
}

TEST_F(Imports, NotFoundNamesEveryPlaceTried) {
    options_.include_dirs = {(root_ / "inc").string()};
    write("a.shape", "import \"nope.shape\";\n");
    Compiled c;
    compile_at(c, "a.shape");
    ASSERT_EQ(c.codes(), std::vector<std::string>{"E0303"});
    const std::string msg = c.diags.errors()[0].message;
    EXPECT_NE(msg.find((root_ / "nope.shape").string()), std::string::npos) << msg;
    EXPECT_NE(msg.find((root_ / "inc" / "nope.shape").string()), std::string::npos) << msg;
}

TEST_F(Imports, EachFileIsLoadedOnce) {
    write("d.shape", "const d = 1;\n");
    write("b.shape", "import \"d.shape\";\nconst b = d + 1;\n");
    write("c.shape", "import \"./d.shape\";\nconst c = d + 2;\n");
    write("a.shape",
          "import \"b.shape\";\nimport \"c.shape\";\nimport \"b.shape\";\n"
          "object o = solid(patch(u in [0, b + c + d], v in [0, 1]) { position: (u, v, 0) });\n");
    Compiled c;
    compile_at(c, "a.shape");
    ASSERT_TRUE(c.ok) << c.diags.render(); // d reached twice is one name, no conflict
    EXPECT_EQ(c.diags.file_count(), 4);
    EXPECT_EQ(c.scene.patches[0].u.hi, 6.0);
}

TEST_F(Imports, CyclesAreReportedWithTheirChain) {
    write("a.shape", "import \"b.shape\";\n");
    write("b.shape", "import \"c.shape\";\n");
    write("c.shape", "import \"a.shape\";\n");
    Compiled c;
    compile_at(c, "a.shape");
    ASSERT_EQ(c.codes(), std::vector<std::string>{"E0304"});
    const std::string msg = c.diags.errors()[0].message;
    EXPECT_NE(msg.find("a.shape -> "), std::string::npos) << msg;
    EXPECT_NE(msg.find("b.shape -> "), std::string::npos) << msg;
    EXPECT_NE(msg.find("c.shape -> "), std::string::npos) << msg;
    write("self.shape", "import \"self.shape\";\n");
    Compiled d;
    compile_at(d, "self.shape");
    EXPECT_EQ(d.codes(), std::vector<std::string>{"E0304"});
}

TEST_F(Imports, OwnNamesShadowImportsAndDifferentImportsConflict) {
    write("one.shape", "const k = 1;\nconst only_one = 5;\n");
    write("two.shape", "const k = 2;\n");
    write(
        "a.shape",
        "import \"one.shape\";\nimport \"two.shape\";\nconst k = 3;\n"
        "object o = solid(patch(u in [0, k + only_one], v in [0, 1]) { position: (u, v, 0) });\n");
    Compiled c;
    compile_at(c, "a.shape");
    ASSERT_TRUE(c.ok) << c.diags.render();
    EXPECT_EQ(c.scene.patches[0].u.hi, 8.0);
    write("b.shape", "import \"one.shape\";\nimport \"two.shape\";\n");
    Compiled d;
    compile_at(d, "b.shape");
    EXPECT_EQ(d.codes(), std::vector<std::string>{"E0308"});
}

TEST_F(Imports, AnImportedFileSharesItsValues) {
    // A top-level value is evaluated once however many files use it: the
    // second use finds the same (memoized) patch, so one object holds it once.
    write("lib.shape", "let p = patch(u in [0, 1], v in [0, 1]) { position: (u, v, 0) };\n");
    write("mid.shape", "import \"lib.shape\";\nlet q = p;\n");
    write("a.shape", "import \"lib.shape\";\nimport \"mid.shape\";\nobject o = solid(p, q);\n");
    Compiled c;
    compile_at(c, "a.shape");
    ASSERT_TRUE(c.ok) << c.diags.render();
    EXPECT_EQ(c.scene.patches.size(), 1u);
    EXPECT_EQ(c.scene.solids[0].patches, (std::vector<int>{0, 0}));
}

TEST_F(Imports, FileImportsCanBeDisabled) {
    options_.allow_file_imports = false;
    write("lib.shape", "const x = 1;\n");
    write("a.shape", "import std.axes;\nimport \"lib.shape\";\n");
    Compiled c;
    compile_at(c, "a.shape");
    EXPECT_EQ(c.codes(), std::vector<std::string>{"E0312"});
}

TEST_F(Imports, CompileSourceResolvesAgainstItsName) {
    write("dir/lib.shape", "const x = 4;\n");
    Compiled c;
    compile(c,
            "import \"lib.shape\";\nobject o = solid(patch(u in [0, x], v in [0, 1]) { position: "
            "(u, v, 0) });",
            options_, (root_ / "dir" / "virtual.shape").string());
    ASSERT_TRUE(c.ok) << c.diags.render();
    EXPECT_EQ(c.scene.patches[0].u.hi, 4.0);
}

TEST_F(Imports, ErrorsInImportedFilesNameThatFile) {
    write("bad.shape", "const x = ;\n");
    write("a.shape", "import \"bad.shape\";\n");
    Compiled c;
    compile_at(c, "a.shape");
    ASSERT_EQ(c.codes(), std::vector<std::string>{"E0202"});
    EXPECT_EQ(c.diags.errors()[0].file, (root_ / "bad.shape").string());
}

TEST(ImportsRoot, MissingRootFile) {
    ir::Scene scene;
    Diagnostics diags;
    EXPECT_FALSE(compile_file("/nonexistent/dir/x.shape", Options{}, scene, diags));
    EXPECT_EQ(diags.codes(), std::vector<std::string>{"E0310"});
}

} // namespace
