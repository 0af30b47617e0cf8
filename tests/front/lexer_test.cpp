// Lexer: token kinds, values and locations, and the lexical errors.
#include "front/lexer.hpp"

#include "front/frontend.hpp"

#include <gtest/gtest.h>

#include <numbers>

using namespace shapes::front;

namespace {

struct Lexed {
    Diagnostics diags;
    std::vector<Token> tokens;
};

void lex_text(Lexed& l, const std::string& text) {
    int file = l.diags.add_file("t.shape", text);
    l.tokens = lex(file, l.diags);
}

std::vector<Tok> kinds(const Lexed& l) {
    std::vector<Tok> out;
    for (const Token& t : l.tokens) out.push_back(t.kind);
    return out;
}

TEST(Lexer, EmptyInputIsJustEof) {
    Lexed l;
    lex_text(l, "");
    EXPECT_EQ(kinds(l), std::vector<Tok>{Tok::Eof});
    EXPECT_FALSE(l.diags.has_errors());
}

TEST(Lexer, KeywordsIdentifiersAndPunctuation) {
    Lexed l;
    lex_text(l, "import const let param fn object if else for in patch true false solid_1 _x "
                "( ) [ ] { } , ; : . .. ..= + - * / < <= > >= == != = && || ! |> | ->");
    std::vector<Tok> want = {
        Tok::KwImport, Tok::KwConst, Tok::KwLet,    Tok::KwParam, Tok::KwFn,    Tok::KwObject,
        Tok::KwIf,     Tok::KwElse,  Tok::KwFor,    Tok::KwIn,    Tok::KwPatch, Tok::KwTrue,
        Tok::KwFalse,  Tok::Ident,   Tok::Ident,    Tok::LParen,  Tok::RParen,  Tok::LBracket,
        Tok::RBracket, Tok::LBrace,  Tok::RBrace,   Tok::Comma,   Tok::Semi,    Tok::Colon,
        Tok::Dot,      Tok::DotDot,  Tok::DotDotEq, Tok::Plus,    Tok::Minus,   Tok::Star,
        Tok::Slash,    Tok::Lt,      Tok::Le,       Tok::Gt,      Tok::Ge,      Tok::EqEq,
        Tok::NotEq,    Tok::Assign,  Tok::AndAnd,   Tok::OrOr,    Tok::Bang,    Tok::Pipe,
        Tok::Bar,      Tok::Arrow,   Tok::Eof};
    EXPECT_EQ(kinds(l), want);
    EXPECT_FALSE(l.diags.has_errors());
}

TEST(Lexer, NumberValues) {
    Lexed l;
    lex_text(l, "1 0.5 2e-3 1.5E+2 72deg 180deg 007");
    ASSERT_EQ(l.tokens.size(), 8u);
    EXPECT_EQ(l.tokens[0].number, 1.0);
    EXPECT_EQ(l.tokens[1].number, 0.5);
    EXPECT_EQ(l.tokens[2].number, 2e-3);
    EXPECT_EQ(l.tokens[3].number, 150.0);
    EXPECT_EQ(l.tokens[4].number, 1.2566370614359172); // fl(72 * fl(pi/180)), reference section 1
    EXPECT_EQ(l.tokens[5].number, std::numbers::pi);
    EXPECT_EQ(l.tokens[6].number, 7.0);
    EXPECT_FALSE(l.diags.has_errors());
}

TEST(Lexer, RangesAndMembersAfterNumbers) {
    Lexed l;
    lex_text(l, "0..n 0..=3 1.x 1...2");
    std::vector<Tok> want = {Tok::Number, Tok::DotDot, Tok::Ident,  Tok::Number, Tok::DotDotEq,
                             Tok::Number, Tok::Number, Tok::Dot,    Tok::Ident,  Tok::Number,
                             Tok::DotDot, Tok::Dot,    Tok::Number, Tok::Eof};
    EXPECT_EQ(kinds(l), want);
}

TEST(Lexer, CommentsAreSkipped) {
    Lexed l;
    lex_text(l, "a // line comment\n/* block\n comment */ b /**/ c");
    EXPECT_EQ(kinds(l), (std::vector<Tok>{Tok::Ident, Tok::Ident, Tok::Ident, Tok::Eof}));
    EXPECT_EQ(l.tokens[1].loc.line, 3);
    EXPECT_EQ(l.tokens[1].loc.col, 13);
}

TEST(Lexer, Locations) {
    Lexed l;
    lex_text(l, "const a =\n\t  12.5;");
    ASSERT_EQ(l.tokens.size(), 6u);
    EXPECT_EQ(l.tokens[1].loc.line, 1);
    EXPECT_EQ(l.tokens[1].loc.col, 7);
    EXPECT_EQ(l.tokens[3].loc.line, 2);
    EXPECT_EQ(l.tokens[3].loc.col, 4); // a tab is one column
    EXPECT_EQ(l.tokens[3].loc.len, 4);
    EXPECT_EQ(l.tokens[3].text, "12.5");
}

TEST(Lexer, StringsAndEscapes) {
    Lexed l;
    lex_text(l, R"(import "a\\b\"c\n\td.shape";)");
    ASSERT_EQ(l.tokens[1].kind, Tok::String);
    EXPECT_EQ(l.tokens[1].str, "a\\b\"c\n\td.shape");
    EXPECT_FALSE(l.diags.has_errors());
}

struct BadInput {
    const char* text;
    const char* code;
};

class LexerError : public testing::TestWithParam<BadInput> {};

TEST_P(LexerError, IsReportedOnceAndLexingGoesOn) {
    Lexed l;
    lex_text(l, std::string(GetParam().text) + "\nafter");
    EXPECT_EQ(l.diags.codes(), std::vector<std::string>{GetParam().code}) << l.diags.render();
    // The token stream stays usable: it ends in Eof, and `after` is lexed
    // unless the error swallowed the rest of the file.
    EXPECT_EQ(l.tokens.back().kind, Tok::Eof);
    if (std::string(GetParam().code) != "E0101") {
        ASSERT_GE(l.tokens.size(), 2u);
        EXPECT_EQ(l.tokens[l.tokens.size() - 2].text, "after");
    }
}

INSTANTIATE_TEST_SUITE_P(Cases, LexerError,
                         testing::Values(BadInput{"/* never closed", "E0101"},
                                         BadInput{"\"never closed", "E0102"},
                                         BadInput{"1e", "E0103"}, BadInput{"1e+", "E0103"},
                                         BadInput{"1.2.3", "E0103"}, BadInput{"2x", "E0103"},
                                         BadInput{"3degx", "E0103"}, BadInput{"1e999", "E0104"},
                                         BadInput{"1e400deg", "E0104"}, BadInput{"$", "E0105"},
                                         BadInput{"\x01", "E0105"}, BadInput{"\xC3\xA9", "E0105"},
                                         BadInput{"\"a\\qb\"", "E0106"}));

TEST(Lexer, ErrorsPointAtTheToken) {
    Lexed l;
    lex_text(l, "const a = 1.2.3;");
    ASSERT_EQ(l.diags.errors().size(), 1u);
    const Diagnostic& d = l.diags.errors()[0];
    EXPECT_EQ(d.line, 1);
    EXPECT_EQ(d.col, 11);
    EXPECT_EQ(d.len, 5);
}

TEST(Lexer, DumpTokens) {
    std::string dump = dump_tokens("t.shape", "let x = 2deg;");
    EXPECT_EQ(dump, "1:1 KwLet\n"
                    "1:5 Ident x\n"
                    "1:7 Assign\n"
                    "1:9 Number 2deg = 0.03490658503988659\n"
                    "1:13 Semi\n"
                    "1:14 Eof\n");
}

} // namespace
