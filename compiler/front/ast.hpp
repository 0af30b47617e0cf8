// The abstract syntax tree: what the parser builds and the resolver annotates.
//
// Nodes own their children through unique_ptr; the tree of one file is owned
// by its Module. Every node has a Loc for diagnostics. An Expr is one struct
// with a kind tag (chibicc style): each kind uses the fields listed beside it
// and leaves the others empty. Invariants after parsing: a Tuple has 2 or 3
// items; a Patch has exactly two parameters; a Call's `arg_names` has one
// entry per argument ("" for a positional one) and named ones come last; the
// pipe `a |> f(b)` is already the call `f(a, b)` (with `piped` set). The
// depth of any expression tree is bounded by Parser's nesting limit, so every
// recursive pass over it is bounded too.
//
// The resolver fills the `ref` of every Name and the `slot`s of every binder:
// a slot indexes the frame of the enclosing "unit" (a fn body, a lambda, or a
// top-level initializer); `frame_size` on units says how many slots a frame has.
#pragma once

#include "diagnostics.hpp"
#include "lexer.hpp"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace shapes::front {

// A type annotation. Any means "not annotated".
#define SHAPES_TYPES(T)                                                                            \
    T(Any, "any")                                                                                  \
    T(Float, "float")                                                                              \
    T(Bool, "bool")                                                                                \
    T(Vec2, "vec2")                                                                                \
    T(Vec3, "vec3")                                                                                \
    T(List, "list")                                                                                \
    T(Profile, "profile")                                                                          \
    T(Patch, "patch")                                                                              \
    T(Solid, "solid")                                                                              \
    T(Csg, "csg")                                                                                  \
    T(Fn, "fn")

enum class TypeName : uint8_t {
#define T(name, text) name,
    SHAPES_TYPES(T)
#undef T
};
const char* type_text(TypeName t);

struct Expr;
struct Decl;
using ExprPtr = std::unique_ptr<Expr>;

enum class ExprKind : uint8_t {
    Number,        // number
    Bool,          // boolean
    Name,          // name, ref
    Tuple,         // items (2 or 3)
    List,          // items
    Comprehension, // clauses, a = element
    Unary,         // op (Minus, Bang), a
    Binary,        // op, a, b
    Call,          // a = callee, items = args, arg_names, arg_locs, piped
    Index,         // a [ b ]
    Member,        // a . name
    If,            // if a { b } else { c }   (b, c are Blocks or an If for `else if`)
    Block,         // lets, a = result
    Lambda,        // params, a = body, captures, frame_size
    Patch,         // patch_params, patch_items
};

// What a Name refers to, filled in by the resolver.
struct Ref {
    enum Kind : uint8_t { Unresolved, Local, Global, Builtin } kind = Unresolved;
    int slot = -1;              // Local: slot in the current frame; Builtin: id
    const Decl* decl = nullptr; // Global: the top-level declaration
};

// `let name: type = value;` in a block or a patch body (also `const`).
struct LetStmt {
    std::string name;
    Loc loc;
    TypeName type = TypeName::Any;
    ExprPtr value;
    int slot = -1;
};

// A parameter of a fn or a lambda.
struct Param {
    std::string name;
    Loc loc;
    TypeName type = TypeName::Any;
    ExprPtr default_value; // may be null
    int slot = -1;
};

// `for var in lo..hi` / `lo..=hi` / `for var in list`.
struct ForClause {
    std::string var;
    Loc loc;
    ExprPtr lo, hi; // a range; `hi` is null when iterating over the list `lo`
    bool inclusive = false;
    int slot = -1;
};

// `u in [lo, hi] periodic` in a patch header.
struct PatchParam {
    std::string name;
    Loc loc;
    ExprPtr lo, hi;
    bool periodic = false;
    int slot = -1;
};

// One item of a patch body, in source order: a field `name: value`, or a
// `let name: type = value;` visible to the items after it.
struct PatchItem {
    bool is_let = false;
    std::string name;
    Loc loc;
    TypeName type = TypeName::Any; // lets only
    ExprPtr value;
    int slot = -1; // lets only
};

struct Capture {
    int outer_slot; // in the frame where the lambda is created
    int inner_slot; // in the lambda's own frame
};

struct Expr {
    ExprKind kind;
    Loc loc;
    double number = 0.0;
    bool boolean = false;
    bool piped = false;
    Tok op = Tok::Eof;
    std::string name;
    ExprPtr a, b, c;
    std::vector<ExprPtr> items;
    std::vector<std::string> arg_names;
    std::vector<Loc> arg_locs; // where each argument's name (or value) starts
    std::vector<ForClause> clauses;
    std::vector<LetStmt> lets;
    std::vector<PatchItem> patch_items;
    std::vector<PatchParam> patch_params;
    std::vector<Param> params;
    std::vector<Capture> captures;
    int frame_size = 0;
    Ref ref;

    Expr(ExprKind k, Loc l) : kind(k), loc(l) {}
};

enum class DeclKind : uint8_t { Import, Const, Let, Param, Fn, Object };
const char* decl_kind_text(DeclKind k);

struct ImportName {
    std::string name;
    Loc loc;
};

struct Module;

struct Decl {
    DeclKind kind;
    Loc loc; // the declared name (for an import: the path)
    std::string name;
    TypeName type = TypeName::Any; // annotation, or a fn's return type
    ExprPtr value;                 // initializer, or a fn's body (a Block)
    std::vector<Param> params;     // Fn
    int frame_size = 0;            // slots for the initializer or body
    const Module* module = nullptr;

    // Import: either a dotted module path or a file path string.
    std::vector<std::string> module_path; // {"std", "primitives"}
    std::string file_path;                // "parts/gear.shape"
    bool is_file_import = false;
    bool selective = false;
    std::vector<ImportName> names; // `(sphere, cylinder)`

    Decl(DeclKind k, Loc l) : kind(k), loc(l) {}
};

using DeclPtr = std::unique_ptr<Decl>;

// A parsed file. `scope` is filled by the module loader: every name visible at
// its top level (its own declarations and everything its imports brought in),
// which is also what a module exports to its importers.
struct Module {
    std::string path; // as shown in diagnostics
    std::string key;  // canonical path: a file is loaded once
    int file = -1;    // Diagnostics file id
    std::vector<DeclPtr> decls;
    std::map<std::string, const Decl*> scope;
};

// The --dump=ast text of a module; one expression on one line.
std::string dump_module_ast(const Module& m);
std::string dump_expr(const Expr& e);

} // namespace shapes::front
