// The lexer: source text to a vector of tokens, by hand.
//
// Invariants: the token vector always ends with one Eof token; every token's
// Loc points into the file it came from; a lexical error is reported once and
// lexing goes on (a bad character is skipped, an unterminated string ends at
// the end of its line, an unterminated comment at the end of the file), so the
// parser always sees a well-formed token stream. Number tokens carry their
// value, already multiplied by pi/180 for the `deg` suffix; malformed or
// too-large numbers are reported here and carry the value 0.
#pragma once

#include "diagnostics.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace shapes::front {

// TOK(Name, spelling): keywords and punctuation have their spelling; the other
// kinds a description used in "expected X, found Y" messages.
#define SHAPES_TOKENS(TOK)                                                                         \
    TOK(Eof, "end of file")                                                                        \
    TOK(Ident, "a name")                                                                           \
    TOK(Number, "a number")                                                                        \
    TOK(String, "a string")                                                                        \
    TOK(KwImport, "import")                                                                        \
    TOK(KwConst, "const")                                                                          \
    TOK(KwLet, "let")                                                                              \
    TOK(KwParam, "param")                                                                          \
    TOK(KwFn, "fn")                                                                                \
    TOK(KwObject, "object")                                                                        \
    TOK(KwIf, "if")                                                                                \
    TOK(KwElse, "else")                                                                            \
    TOK(KwFor, "for")                                                                              \
    TOK(KwIn, "in")                                                                                \
    TOK(KwPatch, "patch")                                                                          \
    TOK(KwTrue, "true")                                                                            \
    TOK(KwFalse, "false")                                                                          \
    TOK(LParen, "(")                                                                               \
    TOK(RParen, ")")                                                                               \
    TOK(LBracket, "[")                                                                             \
    TOK(RBracket, "]")                                                                             \
    TOK(LBrace, "{")                                                                               \
    TOK(RBrace, "}")                                                                               \
    TOK(Comma, ",")                                                                                \
    TOK(Semi, ";")                                                                                 \
    TOK(Colon, ":")                                                                                \
    TOK(Dot, ".")                                                                                  \
    TOK(DotDot, "..")                                                                              \
    TOK(DotDotEq, "..=")                                                                           \
    TOK(Plus, "+")                                                                                 \
    TOK(Minus, "-")                                                                                \
    TOK(Star, "*")                                                                                 \
    TOK(Slash, "/")                                                                                \
    TOK(Lt, "<")                                                                                   \
    TOK(Le, "<=")                                                                                  \
    TOK(Gt, ">")                                                                                   \
    TOK(Ge, ">=")                                                                                  \
    TOK(EqEq, "==")                                                                                \
    TOK(NotEq, "!=")                                                                               \
    TOK(Assign, "=")                                                                               \
    TOK(AndAnd, "&&")                                                                              \
    TOK(OrOr, "||")                                                                                \
    TOK(Bang, "!")                                                                                 \
    TOK(Pipe, "|>")                                                                                \
    TOK(Bar, "|")                                                                                  \
    TOK(Arrow, "->")

enum class Tok : uint8_t {
#define TOK(name, spelling) name,
    SHAPES_TOKENS(TOK)
#undef TOK
};

const char* tok_name(Tok kind);     // "KwImport", "LParen", ...
const char* tok_spelling(Tok kind); // "import", "(", "a name", ...

struct Token {
    Tok kind = Tok::Eof;
    Loc loc;
    std::string_view text; // the exact source text (for a String: without quotes)
    double number = 0.0;   // Number: the value
    std::string str;       // String: the value with escapes applied
};

// Lexes the registered file `file` of `diags`. Errors go to `diags`.
std::vector<Token> lex(int file, Diagnostics& diags);

// "'foo'", "'('", "end of file": how a found token is named in messages.
std::string describe(const Token& t);

} // namespace shapes::front
