// Runs every tests/errors/*.shape (not the helpers in tests/errors/inc/).
//
// A file states what it expects in comments:
//   `// expect error: E0102`  on a line after code: that error at that line;
//                             alone on its line: that error anywhere;
//   `// options: ...`         compile options: `-D name=value`,
//                             `--max-steps=N`, `--max-nodes=N`,
//                             `--max-call-depth=N`, `--max-eval-depth=N`,
//                             `--no-file-imports`.
// The test passes when exactly the expected errors (as a multiset) are
// reported, and every one renders as `file:line:col: error[Ennnn]: message`
// followed by its source line and a caret line.
#include "front/frontend.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <sstream>

namespace fs = std::filesystem;
using namespace shapes;

namespace {

struct Expected {
    std::string code;
    int line; // 0: any line
};

struct Spec {
    std::vector<Expected> errors;
    front::Options options;
};

Spec read_spec(const std::string& path) {
    Spec spec;
    spec.options.stdlib_dir = std::string(SHAPES_ERRORS_DIR) + "/inc/lib";
    std::ifstream in(path);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        size_t at = line.find("// expect error:");
        if (at != std::string::npos) {
            bool alone = line.find_first_not_of(" \t") == at;
            std::istringstream codes(line.substr(at + 16));
            std::string code;
            while (codes >> code) {
                code.erase(std::remove(code.begin(), code.end(), ','), code.end());
                if (!code.empty()) spec.errors.push_back({code, alone ? 0 : n});
            }
        }
        at = line.find("// options:");
        if (at == std::string::npos) continue;
        std::istringstream words(line.substr(at + 11));
        std::string w;
        while (words >> w) {
            auto number = [&](const char* prefix) {
                return std::stol(w.substr(std::strlen(prefix)));
            };
            if (w == "-D" && words >> w) {
                size_t eq = w.find('=');
                spec.options.defines.emplace_back(w.substr(0, eq), w.substr(eq + 1));
            } else if (w.rfind("--max-steps=", 0) == 0) {
                spec.options.max_steps = number("--max-steps=");
            } else if (w.rfind("--max-nodes=", 0) == 0) {
                spec.options.max_nodes = number("--max-nodes=");
            } else if (w.rfind("--max-call-depth=", 0) == 0) {
                spec.options.max_call_depth = static_cast<int>(number("--max-call-depth="));
            } else if (w.rfind("--max-eval-depth=", 0) == 0) {
                spec.options.max_eval_depth = static_cast<int>(number("--max-eval-depth="));
            } else if (w == "--no-file-imports") {
                spec.options.allow_file_imports = false;
            } else {
                ADD_FAILURE() << path << ": unknown option " << w;
            }
        }
    }
    return spec;
}

// `file:line:col: error[Ennnn]: message` (the file name may contain ':').
bool is_header(const std::string& l) {
    size_t at = l.find(": error[E");
    if (at == std::string::npos || l.size() < at + 16 || l.compare(at + 13, 3, "]: ") != 0)
        return false;
    for (size_t i = at + 9; i < at + 13; ++i)
        if (!isdigit(static_cast<unsigned char>(l[i]))) return false;
    // Before it: ...:line:col with both numbers non-empty.
    size_t c2 = l.rfind(':', at - 1),
           c1 = c2 == std::string::npos || c2 == 0 ? std::string::npos : l.rfind(':', c2 - 1);
    if (c1 == std::string::npos || c1 == 0) return false;
    auto digits = [&](size_t b, size_t e) {
        if (b >= e) return false;
        for (size_t i = b; i < e; ++i)
            if (!isdigit(static_cast<unsigned char>(l[i]))) return false;
        return true;
    };
    return digits(c1 + 1, c2) && digits(c2 + 1, at) && at + 16 < l.size();
}

// ` 12 | source text`
bool is_source_line(const std::string& l) {
    size_t bar = l.find(" | ");
    if (bar == std::string::npos || bar < 2 || l[0] != ' ') return false;
    for (size_t i = 1; i < bar; ++i)
        if (!isdigit(static_cast<unsigned char>(l[i]))) return false;
    return true;
}

// `    |    ^~~~`
bool is_caret_line(const std::string& l) {
    size_t bar = l.find(" | ");
    if (bar == std::string::npos || l.find_first_not_of(' ') != bar + 1) return false;
    size_t caret = l.find_first_not_of(" \t", bar + 3);
    if (caret == std::string::npos || l[caret] != '^') return false;
    return l.find_first_not_of('~', caret + 1) == std::string::npos;
}

std::vector<std::string> error_files() {
    std::vector<std::string> files;
    for (const auto& entry : fs::directory_iterator(SHAPES_ERRORS_DIR))
        if (entry.is_regular_file() && entry.path().extension() == ".shape")
            files.push_back(entry.path().filename().string());
    std::sort(files.begin(), files.end());
    return files;
}

class ErrorFile : public testing::TestWithParam<std::string> {};

TEST_P(ErrorFile, ReportsExactlyTheExpectedErrors) {
    const std::string path = std::string(SHAPES_ERRORS_DIR) + "/" + GetParam();
    Spec spec = read_spec(path);
    ASSERT_FALSE(spec.errors.empty()) << path << " has no `// expect error:` line";

    ir::Scene scene;
    front::Diagnostics diags;
    EXPECT_FALSE(front::compile_file(path, spec.options, scene, diags));
    const std::string rendered = diags.render();

    std::vector<front::Diagnostic> actual = diags.errors();
    std::vector<Expected> missing;
    for (const Expected& want : spec.errors) {
        auto hit = std::find_if(actual.begin(), actual.end(), [&](const front::Diagnostic& d) {
            return front::code_info(d.code).code == want.code &&
                   (want.line == 0 || (d.line == want.line && d.file == path));
        });
        if (hit == actual.end())
            missing.push_back(want);
        else
            actual.erase(hit);
    }
    for (const Expected& m : missing)
        ADD_FAILURE() << "expected " << m.code
                      << (m.line ? " at line " + std::to_string(m.line) : std::string())
                      << ", not reported";
    for (const front::Diagnostic& d : actual)
        ADD_FAILURE() << "unexpected " << front::code_info(d.code).code << " at " << d.file << ":"
                      << d.line;

    // Every error renders as header, source line, caret line.
    std::istringstream lines(rendered);
    std::vector<std::string> all;
    for (std::string l; std::getline(lines, l);) all.push_back(l);

    size_t headers = 0;
    for (size_t i = 0; i < all.size(); ++i) {
        if (all[i].find(": error[") == std::string::npos) continue;
        ++headers;
        EXPECT_TRUE(is_header(all[i])) << all[i];
        ASSERT_LT(i + 2, all.size()) << rendered;
        EXPECT_TRUE(is_source_line(all[i + 1])) << all[i + 1];
        EXPECT_TRUE(is_caret_line(all[i + 2])) << all[i + 2];
    }
    EXPECT_EQ(headers, diags.errors().size()) << rendered;
    if (HasFailure()) std::cerr << rendered;
}

INSTANTIATE_TEST_SUITE_P(Files, ErrorFile, testing::ValuesIn(error_files()),
                         [](const testing::TestParamInfo<std::string>& info) {
                             std::string name = info.param.substr(0, info.param.size() - 6);
                             for (char& c : name)
                                 if (!isalnum(static_cast<unsigned char>(c))) c = '_';
                             return name;
                         });

TEST(ErrorFiles, ThereAreEnough) {
    EXPECT_GE(error_files().size(), 24u);
}

} // namespace
