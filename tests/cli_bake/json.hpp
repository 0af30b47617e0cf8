// A small strict JSON (RFC 8259) parser for the command line tests: enough
// to check that `shapesc bake --json` writes a document that parses and to
// read its values. Refuses trailing commas, comments, single quotes, bare
// words other than true/false/null, leading zeros, control characters in
// strings, bad escapes and anything after the document.
#pragma once

#include <cctype>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace shapes::test::json {

struct Value {
    enum Kind { Null, Bool, Number, String, Array, Object } kind = Null;
    bool boolean = false;
    double number = 0;
    std::string string;
    std::vector<Value> array;
    std::map<std::string, Value> object;

    bool has(const std::string& k) const { return kind == Object && object.count(k); }
    const Value& operator[](const std::string& k) const { return object.at(k); }
    const Value& operator[](size_t i) const { return array.at(i); }
};

class Parser {
  public:
    explicit Parser(const std::string& text) : s_(text) {}
    // The document, or nullptr with error() set.
    std::unique_ptr<Value> parse() {
        auto v = std::make_unique<Value>();
        space();
        if (!value(*v, 0)) return nullptr;
        space();
        if (i_ != s_.size()) return fail("text after the document");
        return v;
    }
    const std::string& error() const { return error_; }

  private:
    std::nullptr_t fail(const std::string& what) {
        if (error_.empty()) error_ = "offset " + std::to_string(i_) + ": " + what;
        return nullptr;
    }
    void space() {
        while (i_ < s_.size() &&
               (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r'))
            ++i_;
    }
    bool literal(const char* word) {
        const std::string w = word;
        if (s_.compare(i_, w.size(), w) != 0) return false;
        i_ += w.size();
        return true;
    }
    bool value(Value& v, int depth) {
        if (depth > 64) return fail("nested too deeply"), false;
        if (i_ >= s_.size()) return fail("unexpected end"), false;
        const char c = s_[i_];
        if (c == '{') return object(v, depth);
        if (c == '[') return array(v, depth);
        if (c == '"') {
            v.kind = Value::String;
            return string(v.string);
        }
        if (literal("true")) {
            v.kind = Value::Bool;
            v.boolean = true;
            return true;
        }
        if (literal("false")) {
            v.kind = Value::Bool;
            return true;
        }
        if (literal("null")) return true;
        return number(v);
    }
    bool number(Value& v) {
        const size_t start = i_;
        if (i_ < s_.size() && s_[i_] == '-') ++i_;
        if (i_ >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[i_])))
            return fail("expected a value"), false;
        if (s_[i_] == '0' && i_ + 1 < s_.size() &&
            std::isdigit(static_cast<unsigned char>(s_[i_ + 1])))
            return fail("leading zero"), false;
        auto digits = [&] {
            size_t n = 0;
            while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_, ++n;
            return n;
        };
        digits();
        if (i_ < s_.size() && s_[i_] == '.') {
            ++i_;
            if (!digits()) return fail("digits expected after '.'"), false;
        }
        if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
            ++i_;
            if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
            if (!digits()) return fail("digits expected in the exponent"), false;
        }
        v.kind = Value::Number;
        v.number = std::strtod(s_.substr(start, i_ - start).c_str(), nullptr);
        return true;
    }
    bool string(std::string& out) {
        ++i_; // opening quote
        while (i_ < s_.size()) {
            const unsigned char c = static_cast<unsigned char>(s_[i_++]);
            if (c == '"') return true;
            if (c < 0x20) return fail("control character in a string"), false;
            if (c != '\\') {
                out += char(c);
                continue;
            }
            if (i_ >= s_.size()) break;
            const char e = s_[i_++];
            switch (e) {
            case '"':
            case '\\':
            case '/':
                out += e;
                break;
            case 'b':
                out += '\b';
                break;
            case 'f':
                out += '\f';
                break;
            case 'n':
                out += '\n';
                break;
            case 'r':
                out += '\r';
                break;
            case 't':
                out += '\t';
                break;
            case 'u': {
                if (i_ + 4 > s_.size()) return fail("short \\u escape"), false;
                unsigned code = 0;
                for (int k = 0; k < 4; ++k) {
                    const char h = s_[i_++];
                    if (!std::isxdigit(static_cast<unsigned char>(h)))
                        return fail("bad \\u escape"), false;
                    code = code * 16 + unsigned(std::isdigit(static_cast<unsigned char>(h))
                                                    ? h - '0'
                                                    : std::tolower(h) - 'a' + 10);
                }
                // The reports only escape control characters (ASCII).
                if (code < 0x80)
                    out += char(code);
                else
                    out += '?';
                break;
            }
            default:
                return fail(std::string("bad escape \\") + e), false;
            }
        }
        return fail("unterminated string"), false;
    }
    bool array(Value& v, int depth) {
        v.kind = Value::Array;
        ++i_;
        space();
        if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
        for (;;) {
            space();
            v.array.emplace_back();
            if (!value(v.array.back(), depth + 1)) return false;
            space();
            if (i_ < s_.size() && s_[i_] == ',') {
                ++i_;
                continue;
            }
            if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
            return fail("expected ',' or ']'"), false;
        }
    }
    bool object(Value& v, int depth) {
        v.kind = Value::Object;
        ++i_;
        space();
        if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
        for (;;) {
            space();
            if (i_ >= s_.size() || s_[i_] != '"') return fail("expected a key"), false;
            std::string key;
            if (!string(key)) return false;
            if (v.object.count(key)) return fail("duplicate key '" + key + "'"), false;
            space();
            if (i_ >= s_.size() || s_[i_] != ':') return fail("expected ':'"), false;
            ++i_;
            space();
            if (!value(v.object[key], depth + 1)) return false;
            space();
            if (i_ < s_.size() && s_[i_] == ',') {
                ++i_;
                continue;
            }
            if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
            return fail("expected ',' or '}'"), false;
        }
    }

    const std::string& s_;
    size_t i_ = 0;
    std::string error_;
};

} // namespace shapes::test::json
