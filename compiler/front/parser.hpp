// The parser: tokens to an AST, by recursive descent with precedence climbing
// for binary operators. See parser.cpp for the grammar.
#pragma once

#include "ast.hpp"
#include "diagnostics.hpp"

#include <memory>

namespace shapes::front {

// Expressions nested deeper than this (parentheses, blocks, operator chains)
// are an error, so no later recursive pass can overflow the stack.
constexpr int kMaxNesting = 256;

// Lexes and parses the registered file `file`. Always returns a module; the
// declarations that had syntax errors are left out of it.
std::unique_ptr<Module> parse_module(int file, Diagnostics& diags);

// Parses the whole of file `file` as one expression (for -D values). Returns
// null, with an error reported, when it is not exactly one expression.
ExprPtr parse_expression(int file, Diagnostics& diags);

} // namespace shapes::front
