// The hand-written lexer. One pass over the bytes of a file; see lexer.hpp for
// the invariants (always ends in Eof, errors reported once and skipped).
//
// Grammar of the tokens:
//   ident   = [A-Za-z_][A-Za-z0-9_]*            (keywords are reserved idents)
//   number  = digit+ ("." digit+)? ([eE] [+-]? digit+)? "deg"?
//   string  = '"' (char | '\' [\\"nt])* '"'     (no newline inside)
//   comment = "//" to end of line | "/*" ... "*/" (not nested)
// A number directly followed by a letter other than the `deg` suffix, by a
// second ".digit", or by an exponent without digits is malformed: `2x`,
// `1.2.3` and `1e` are errors, not two tokens. `1..2` is 1, `..`, 2.
#include "lexer.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace shapes::front {

namespace {

struct TokInfo {
    const char* name;
    const char* spelling;
};
const TokInfo kTokInfo[] = {
#define TOK(name, spelling) {#name, spelling},
    SHAPES_TOKENS(TOK)
#undef TOK
};

struct Keyword {
    std::string_view text;
    Tok kind;
};
const Keyword kKeywords[] = {
    {"import", Tok::KwImport}, {"const", Tok::KwConst}, {"let", Tok::KwLet},
    {"param", Tok::KwParam},   {"fn", Tok::KwFn},       {"object", Tok::KwObject},
    {"if", Tok::KwIf},         {"else", Tok::KwElse},   {"for", Tok::KwFor},
    {"in", Tok::KwIn},         {"patch", Tok::KwPatch}, {"true", Tok::KwTrue},
    {"false", Tok::KwFalse},
};

bool is_digit(char c) {
    return c >= '0' && c <= '9';
}
bool is_ident_start(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool is_ident_char(char c) {
    return is_ident_start(c) || is_digit(c);
}

class Lexer {
  public:
    Lexer(int file, Diagnostics& diags) : file_(file), diags_(diags), src_(diags.file_text(file)) {}

    std::vector<Token> run() {
        std::vector<Token> out;
        for (;;) {
            skip_space_and_comments();
            Token t = next();
            out.push_back(std::move(t));
            if (out.back().kind == Tok::Eof) break;
        }
        return out;
    }

  private:
    char peek(size_t ahead = 0) const {
        return pos_ + ahead < src_.size() ? src_[pos_ + ahead] : '\0';
    }
    bool at_end() const { return pos_ >= src_.size(); }

    Loc loc_at(size_t begin, size_t end) const {
        return Loc{file_, line_, static_cast<int>(begin - line_start_) + 1,
                   static_cast<int>(end - begin)};
    }
    void newline() {
        ++line_;
        line_start_ = pos_;
    }

    void skip_space_and_comments() {
        while (!at_end()) {
            char c = peek();
            if (c == '\n') {
                ++pos_;
                newline();
            } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
                ++pos_;
            } else if (c == '/' && peek(1) == '/') {
                while (!at_end() && peek() != '\n') ++pos_;
            } else if (c == '/' && peek(1) == '*') {
                Loc start = loc_at(pos_, pos_ + 2);
                pos_ += 2;
                bool closed = false;
                while (!at_end()) {
                    if (peek() == '*' && peek(1) == '/') {
                        pos_ += 2;
                        closed = true;
                        break;
                    }
                    if (peek() == '\n') {
                        ++pos_;
                        newline();
                    } else {
                        ++pos_;
                    }
                }
                if (!closed) diags_.error(Code::E0101, start);
            } else {
                break;
            }
        }
    }

    Token make(Tok kind, size_t begin) {
        Token t;
        t.kind = kind;
        t.loc = loc_at(begin, pos_);
        t.text = src_.substr(begin, pos_ - begin);
        return t;
    }

    Token next() {
        size_t begin = pos_;
        if (at_end()) return make(Tok::Eof, begin);
        char c = peek();
        if (is_ident_start(c)) return ident(begin);
        if (is_digit(c)) return number(begin);
        if (c == '"') return string(begin);
        auto op = [&](size_t n, Tok kind) {
            pos_ += n;
            return make(kind, begin);
        };
        char d = peek(1);
        switch (c) {
        case '(':
            return op(1, Tok::LParen);
        case ')':
            return op(1, Tok::RParen);
        case '[':
            return op(1, Tok::LBracket);
        case ']':
            return op(1, Tok::RBracket);
        case '{':
            return op(1, Tok::LBrace);
        case '}':
            return op(1, Tok::RBrace);
        case ',':
            return op(1, Tok::Comma);
        case ';':
            return op(1, Tok::Semi);
        case ':':
            return op(1, Tok::Colon);
        case '+':
            return op(1, Tok::Plus);
        case '*':
            return op(1, Tok::Star);
        case '/':
            return op(1, Tok::Slash);
        case '.':
            if (d == '.') return peek(2) == '=' ? op(3, Tok::DotDotEq) : op(2, Tok::DotDot);
            return op(1, Tok::Dot);
        case '-':
            return d == '>' ? op(2, Tok::Arrow) : op(1, Tok::Minus);
        case '<':
            return d == '=' ? op(2, Tok::Le) : op(1, Tok::Lt);
        case '>':
            return d == '=' ? op(2, Tok::Ge) : op(1, Tok::Gt);
        case '=':
            return d == '=' ? op(2, Tok::EqEq) : op(1, Tok::Assign);
        case '!':
            return d == '=' ? op(2, Tok::NotEq) : op(1, Tok::Bang);
        case '&':
            if (d == '&') return op(2, Tok::AndAnd);
            break;
        case '|':
            if (d == '|') return op(2, Tok::OrOr);
            if (d == '>') return op(2, Tok::Pipe);
            return op(1, Tok::Bar);
        default:
            break;
        }
        bad_char(begin);
        return next_after_error();
    }

    Token next_after_error() {
        skip_space_and_comments();
        return next();
    }

    void bad_char(size_t begin) {
        unsigned char c = static_cast<unsigned char>(peek());
        ++pos_;
        char buf[64];
        if (c >= 0x20 && c < 0x7F) {
            std::snprintf(buf, sizeof buf, "'%c'", c);
        } else if (c >= 0x80) {
            // One report for a whole UTF-8 sequence, not one per byte.
            std::string bytes;
            std::snprintf(buf, sizeof buf, "%02X", c);
            bytes = buf;
            while (!at_end() && (static_cast<unsigned char>(peek()) & 0xC0) == 0x80) {
                std::snprintf(buf, sizeof buf, " %02X", static_cast<unsigned char>(src_[pos_++]));
                bytes += buf;
            }
            std::snprintf(buf, sizeof buf, "(non-ASCII bytes %s)", bytes.c_str());
        } else {
            std::snprintf(buf, sizeof buf, "(byte 0x%02X)", c);
        }
        diags_.error(Code::E0105, loc_at(begin, pos_), {buf});
    }

    Token ident(size_t begin) {
        while (is_ident_char(peek())) ++pos_;
        std::string_view text = src_.substr(begin, pos_ - begin);
        for (const Keyword& k : kKeywords)
            if (k.text == text) return make(k.kind, begin);
        return make(Tok::Ident, begin);
    }

    Token number(size_t begin) {
        const char* problem = nullptr;
        while (is_digit(peek())) ++pos_;
        if (peek() == '.' && is_digit(peek(1))) {
            ++pos_;
            while (is_digit(peek())) ++pos_;
            if (peek() == '.' && is_digit(peek(1))) {
                problem = "a number has at most one decimal point";
                while (peek() == '.' && is_digit(peek(1))) {
                    ++pos_;
                    while (is_digit(peek())) ++pos_;
                }
            }
        }
        if (peek() == 'e' || peek() == 'E') {
            size_t sign = (peek(1) == '+' || peek(1) == '-') ? 1 : 0;
            pos_ += 1 + sign;
            if (is_digit(peek())) {
                while (is_digit(peek())) ++pos_;
            } else if (!problem) {
                problem = "the exponent has no digits";
            }
        }
        size_t mantissa_end = pos_;
        bool deg = false;
        if (is_ident_char(peek())) {
            size_t suffix = pos_;
            while (is_ident_char(peek())) ++pos_;
            std::string_view s = src_.substr(suffix, pos_ - suffix);
            if (s == "deg")
                deg = true;
            else if (!problem)
                problem = "a number can only have the suffix 'deg'";
        }
        Token t = make(Tok::Number, begin);
        if (problem) {
            diags_.error(Code::E0103, t.loc, {t.text, problem});
            return t;
        }
        std::string digits(src_.substr(begin, mantissa_end - begin));
        errno = 0;
        double v = std::strtod(digits.c_str(), nullptr);
        if (std::isinf(v)) {
            diags_.error(Code::E0104, t.loc, {t.text});
            return t;
        }
        t.number = deg ? v * (std::numbers::pi / 180.0) : v;
        if (std::isinf(t.number)) {
            diags_.error(Code::E0104, t.loc, {t.text});
            t.number = 0.0;
        }
        return t;
    }

    Token string(size_t begin) {
        ++pos_; // opening quote
        std::string value;
        for (;;) {
            if (at_end() || peek() == '\n') {
                diags_.error(Code::E0102, loc_at(begin, begin + 1));
                Token t = make(Tok::String, begin);
                t.str = std::move(value);
                return t;
            }
            char c = peek();
            if (c == '"') {
                ++pos_;
                break;
            }
            if (c == '\\') {
                char e = peek(1);
                size_t esc = pos_;
                pos_ += (e == '\n' || e == '\0') ? 1 : 2;
                switch (e) {
                case '\\':
                    value += '\\';
                    break;
                case '"':
                    value += '"';
                    break;
                case 'n':
                    value += '\n';
                    break;
                case 't':
                    value += '\t';
                    break;
                default: {
                    std::string shown = "\\";
                    if (e >= 0x20 && e < 0x7F) shown += e;
                    diags_.error(Code::E0106, loc_at(esc, pos_), {shown});
                }
                }
                continue;
            }
            value += c;
            ++pos_;
        }
        Token t = make(Tok::String, begin);
        t.str = std::move(value);
        return t;
    }

    int file_;
    Diagnostics& diags_;
    std::string_view src_;
    size_t pos_ = 0;
    int line_ = 1;
    size_t line_start_ = 0;
};

} // namespace

const char* tok_name(Tok kind) {
    return kTokInfo[static_cast<size_t>(kind)].name;
}
const char* tok_spelling(Tok kind) {
    return kTokInfo[static_cast<size_t>(kind)].spelling;
}

std::string describe(const Token& t) {
    switch (t.kind) {
    case Tok::Eof:
        return "end of file";
    case Tok::Ident:
    case Tok::Number:
        return "'" + std::string(t.text) + "'";
    case Tok::String:
        return "a string";
    default:
        return "'" + std::string(tok_spelling(t.kind)) + "'";
    }
}

std::vector<Token> lex(int file, Diagnostics& diags) {
    return Lexer(file, diags).run();
}

} // namespace shapes::front
