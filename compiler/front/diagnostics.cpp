// Error collection and rendering; see diagnostics.hpp for the format and the
// invariants (report order kept, duplicates dropped, a cap on kept errors).
#include "diagnostics.hpp"

#include <algorithm>

namespace shapes::front {

namespace {
const CodeInfo kCodes[] = {
#define ERR(code, name, format) {#code, #name, format},
#include "errors.def"
};
} // namespace

const CodeInfo& code_info(Code code) {
    return kCodes[static_cast<size_t>(code)];
}
int code_count() {
    return static_cast<int>(std::size(kCodes));
}

std::string format_message(std::string_view format, std::initializer_list<std::string_view> args) {
    std::string out;
    auto arg = args.begin();
    for (size_t i = 0; i < format.size(); ++i) {
        if (format[i] == '{' && i + 1 < format.size() && format[i + 1] == '}') {
            if (arg != args.end()) out += *arg++;
            ++i;
        } else {
            out += format[i];
        }
    }
    return out;
}

int Diagnostics::add_file(std::string name, std::string text) {
    auto f = std::make_unique<File>();
    f->name = std::move(name);
    f->text = std::move(text);
    f->line_starts.push_back(0);
    for (size_t i = 0; i < f->text.size(); ++i)
        if (f->text[i] == '\n') f->line_starts.push_back(i + 1);
    files_.push_back(std::move(f));
    return static_cast<int>(files_.size()) - 1;
}

void Diagnostics::add(Diagnostic d) {
    auto key = std::make_tuple(static_cast<int>(d.code), d.file, d.line, d.col, d.message);
    if (!seen_.insert(key).second) return;
    ++total_;
    constexpr size_t kMaxNotes = 8;
    for (size_t i = calls_.size(); i-- > 0;) {
        if (d.notes.size() == kMaxNotes) {
            d.notes.push_back("... and " + std::to_string(i + 1) + " more calls");
            break;
        }
        const CallSite& c = calls_[i];
        std::string where = c.loc.file >= 0 && c.loc.file < file_count()
                                ? files_[c.loc.file]->name + ":" + std::to_string(c.loc.line) +
                                      ":" + std::to_string(c.loc.col)
                                : "?";
        std::string callee(c.callee);
        d.notes.push_back("in " + (callee == "a lambda" ? callee : "'" + callee + "'") +
                          ", called at " + where);
    }
    if (errors_.size() < max_errors_) errors_.push_back(std::move(d));
}

void Diagnostics::error(Code code, Loc loc, std::initializer_list<std::string_view> args) {
    Diagnostic d;
    d.code = code;
    d.message = format_message(code_info(code).format, args);
    if (loc.file >= 0 && loc.file < file_count()) {
        d.file = files_[loc.file]->name;
        d.line = loc.line;
        d.col = loc.col;
        d.len = std::max(1, loc.len);
        d.file_id = loc.file;
    }
    add(std::move(d));
}

void Diagnostics::error_in(Code code, const std::string& file,
                           std::initializer_list<std::string_view> args) {
    Diagnostic d;
    d.code = code;
    d.file = file;
    d.message = format_message(code_info(code).format, args);
    add(std::move(d));
}

std::vector<std::string> Diagnostics::codes() const {
    std::vector<std::string> out;
    for (const Diagnostic& d : errors_) out.push_back(code_info(d.code).code);
    return out;
}

std::string_view Diagnostics::line_text(const File& f, int line) const {
    if (line < 1 || static_cast<size_t>(line) > f.line_starts.size()) return {};
    size_t begin = f.line_starts[line - 1];
    size_t end = f.text.find('\n', begin);
    if (end == std::string::npos) end = f.text.size();
    if (end > begin && f.text[end - 1] == '\r') --end;
    return std::string_view(f.text).substr(begin, end - begin);
}

std::string Diagnostics::render() const {
    std::string out;
    for (const Diagnostic& d : errors_) {
        const char* code = code_info(d.code).code;
        if (d.line == 0) {
            out += d.file + ": error[" + code + "]: " + d.message + "\n";
            continue;
        }
        out += d.file + ":" + std::to_string(d.line) + ":" + std::to_string(d.col) + ": error[" +
               code + "]: " + d.message + "\n";
        if (d.file_id < 0) continue;
        const File* file = files_[d.file_id].get();
        std::string_view text = line_text(*file, d.line);
        std::string number = std::to_string(d.line);
        std::string gutter(number.size(), ' ');
        out += " " + number + " | " + std::string(text) + "\n";
        // The caret line copies tabs so it lines up under tab-indented code, and
        // skips UTF-8 continuation bytes so a multi-byte character is one column.
        std::string caret = " " + gutter + " | ";
        size_t col = static_cast<size_t>(d.col - 1);
        for (size_t i = 0; i < col && i < text.size(); ++i) {
            unsigned char c = static_cast<unsigned char>(text[i]);
            if (c == '\t')
                caret += '\t';
            else if ((c & 0xC0) != 0x80)
                caret += ' ';
        }
        size_t room = text.size() > col ? text.size() - col : 1;
        size_t len = std::clamp<size_t>(static_cast<size_t>(d.len), 1, room);
        caret += '^';
        caret += std::string(len - 1, '~');
        out += caret + "\n";
        for (const std::string& note : d.notes) out += "note: " + note + "\n";
    }
    if (total_ > errors_.size())
        out += "note: " + std::to_string(total_ - errors_.size()) + " more error" +
               (total_ - errors_.size() == 1 ? "" : "s") + " not shown\n";
    return out;
}

// Optimal string alignment distance: insertions, deletions, substitutions
// and transpositions of neighbours (the commonest typo) cost one each.
size_t edit_distance(std::string_view a, std::string_view b) {
    const size_t n = a.size(), m = b.size();
    std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
    for (size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (size_t i = 1; i <= n; ++i) {
        for (size_t j = 1; j <= m; ++j) {
            size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    }
    return d[n][m];
}

std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates) {
    // Ties go to the alphabetically first name, so the output is deterministic.
    // Close means at most one edit per three characters: none for a one-letter name.
    const size_t limit = (name.size() + 1) / 3;
    const std::string* best = nullptr;
    size_t best_d = limit + 1;
    for (const std::string& c : candidates) {
        if (c == name) continue;
        size_t d = edit_distance(name, c);
        if (d < best_d || (d == best_d && best && c < *best)) {
            best = &c;
            best_d = d;
        }
    }
    return best ? " (did you mean '" + *best + "'?)" : "";
}

} // namespace shapes::front
