// The module loader: the root file and, transitively, everything it imports.
//
// `import std;` is <stdlib>/std.shape and `import std.shapes;` is
// <stdlib>/std/shapes.shape (dots are folders), then the same relative path in
// each -I directory; `import "rel/file.shape";` is relative to the importing
// file, then to each -I directory. Invariants: a file (by canonical path) is
// loaded and parsed once; an import of a file still being loaded is a cycle,
// reported with its chain, and ignored; modules are stored in completion
// order, so every module comes after the modules it imports (the root last).
//
// A module's scope is its own top-level names plus the names its imports bring
// (all of an imported module's scope, or only the names listed in `(...)`);
// it is also what the module exports, less the names that begin with `_`
// (private to the file). An own name shadows an imported one;
// two imports that bring one name for different declarations are an error,
// as are two top-level declarations of one name.
#pragma once

#include "ast.hpp"
#include "frontend.hpp"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace shapes::front {

struct Program {
    std::vector<std::unique_ptr<Module>> modules; // imports before importers
    const Module* root = nullptr;
    // A file had lexical or syntax errors, or an import failed: names may be
    // missing, so resolving would report errors that are only echoes.
    bool incomplete = false;
};

// Loads `text` (named `name`) and all it imports into `program`.
void load_program(const std::string& name, std::string_view text, const Options& options,
                  Diagnostics& diags, Program& program);

// The stdlib folder in effect: options.stdlib_dir, or SHAPES_STDLIB_DIR if empty.
std::string stdlib_dir(const Options& options);

// Reads a whole file; false if it cannot be read (`error` says why).
bool read_file(const std::string& path, std::string& text, std::string& error);

} // namespace shapes::front
