// The front end's one entry point: source files in, a lowered ir::Scene out.
// Pipeline inside: lex -> parse -> resolve names -> check types -> evaluate
// (inline functions, unroll loops, fold constants) into the expression graph.
// The front end knows nothing of backends or the runtime.
#pragma once

#include "../ir/scene.hpp"
#include "diagnostics.hpp"

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shapes::front {

struct Options {
    // -I: searched, in order, after the importing file's folder (for
    // `import "f.shape";`) or after the stdlib folder (for `import a.b;`).
    std::vector<std::string> include_dirs;
    std::string stdlib_dir; // where `import std;` finds std.shape; empty: SHAPES_STDLIB_DIR
    std::vector<std::pair<std::string, std::string>> defines; // -D name=value
    // Resource limits, so that no input hangs the compiler.
    int max_call_depth = 256;
    long max_steps = 50'000'000; // evaluator steps
    long max_nodes = 20'000'000; // graph nodes
    // Nesting of the evaluator's own recursion (expressions inside calls
    // inside expressions). compile_source runs on a thread with 16 KiB of
    // stack per level (at least 8 MiB), so this bound is safe in any build.
    int max_eval_depth = 4000;
    // False: `import "file";` and -I are refused, only the stdlib is read (the fuzzer).
    bool allow_file_imports = true;
};

// Compiles the file at `path`. Returns false when any error was reported.
bool compile_file(const std::string& path, const Options& options, ir::Scene& scene,
                  Diagnostics& diags);

// The same, from text in memory (used by the fuzzer and by tests); `name`
// stands for the file in diagnostics and is the base for relative imports.
bool compile_source(const std::string& name, std::string_view text, const Options& options,
                    ir::Scene& scene, Diagnostics& diags);

// --dump=tokens and --dump=ast: printable forms of the first two passes.
// Any errors are rendered after the dump.
std::string dump_tokens(const std::string& name, std::string_view text);
std::string dump_ast(const std::string& name, std::string_view text);
// The same, with errors going to `diags` instead.
std::string dump_tokens(const std::string& name, std::string_view text, Diagnostics& diags);
std::string dump_ast(const std::string& name, std::string_view text, Diagnostics& diags);

} // namespace shapes::front
