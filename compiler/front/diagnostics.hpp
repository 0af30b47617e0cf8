// Diagnostics: the front end's error collector and renderer.
//
// Every error has a code from the one table in errors.def (E01xx lexical,
// E02xx syntax, E03xx names and imports, E04xx types and domains, E05xx
// evaluation limits), a location and a message formatted from the table's
// pattern. The collector owns a copy of every source text it was given, so
// render() can print the offending line with a caret under the span:
//
//   wheel.shape:3:9: error[E0102]: unterminated string
//    3 | let x = "abc
//      |         ^~~~
//
// Invariants: errors are kept in the order they were reported; an error equal
// to an earlier one (same code, place and message) is dropped, so a mistake in
// a function inlined many times is reported once; after `max_errors` errors
// further reports are counted but not kept.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace shapes::front {

enum class Code : uint16_t {
#define ERR(code, name, format) code,
#include "errors.def"
};

struct CodeInfo {
    const char* code; // "E0102"
    const char* name; // "unterminated_string"
    const char* format;
};
const CodeInfo& code_info(Code code);
int code_count(); // codes are 0 .. code_count() - 1

// A span in a source file registered with Diagnostics. Lines and columns are
// 1-based; columns count bytes. `file` < 0 means "no location".
struct Loc {
    int file = -1;
    int line = 0;
    int col = 0;
    int len = 1;
};

struct Diagnostic {
    Code code = Code::E0101;
    std::string file; // the file's name as registered
    int line = 0;     // 0: no source position
    int col = 0;
    int len = 1;
    std::string message;
    int file_id = -1;               // the registered file, for rendering; -1 if none
    std::vector<std::string> notes; // the call chain, innermost call first
};

// A call the evaluator is inside of: `callee` was called at `loc`.
struct CallSite {
    std::string_view callee; // "f", or "a lambda"; must outlive the report
    Loc loc;
};

class Diagnostics {
  public:
    explicit Diagnostics(size_t max_errors = 50) : max_errors_(max_errors) {}

    // Registers a source text for locations and rendering; returns its id.
    int add_file(std::string name, std::string text);
    const std::string& file_name(int file) const { return files_[file]->name; }
    std::string_view file_text(int file) const { return files_[file]->text; }
    int file_count() const { return static_cast<int>(files_.size()); }

    void error(Code code, Loc loc, std::initializer_list<std::string_view> args = {});
    // An error with no source position (e.g. a root file that cannot be read).
    void error_in(Code code, const std::string& file, std::initializer_list<std::string_view> args);

    // The calls being evaluated, outermost first. An error reported while
    // this is not empty gets the chain as notes ("in 'f', called at ...").
    std::vector<CallSite>& call_stack() { return calls_; }

    bool has_errors() const { return total_ > 0; }
    size_t error_count() const { return total_; }
    const std::vector<Diagnostic>& errors() const { return errors_; }
    // The codes of the kept errors, in order, e.g. {"E0301", "E0402"}.
    std::vector<std::string> codes() const;

    // Every kept error as `file:line:col: error[Ennnn]: message`, the source
    // line, a caret line and its notes; then a count of the errors not kept.
    std::string render() const;

  private:
    struct File {
        std::string name;
        std::string text;
        std::vector<size_t> line_starts;
    };
    void add(Diagnostic d);
    std::string_view line_text(const File& f, int line) const;

    size_t max_errors_;
    size_t total_ = 0;
    std::vector<std::unique_ptr<File>> files_;
    std::vector<Diagnostic> errors_;
    std::vector<CallSite> calls_;
    std::set<std::tuple<int, std::string, int, int, std::string>> seen_;
};

// Fills `{}` placeholders of `format` with `args` in order.
std::string format_message(std::string_view format, std::initializer_list<std::string_view> args);

// The edit distance (with transpositions), for "did you mean" suggestions.
size_t edit_distance(std::string_view a, std::string_view b);
// " (did you mean 'x'?)" for the closest candidate within a small distance,
// or "" when none is close.
std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates);

} // namespace shapes::front
