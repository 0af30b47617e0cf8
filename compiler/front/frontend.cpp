// The front end's pipeline, as one straight list: load (lex + parse every
// file, following imports) -> resolve names and static checks -> apply -D
// overrides -> evaluate each object of the root file -> lower it into the
// scene (every const/let/param of the root file is evaluated too, for its
// errors). Resolving is skipped when loading left the program incomplete (a
// lexical or syntax error, or an import that failed) and evaluating when
// anything before it failed, so an error is not followed by the errors it
// caused (an unknown name after a syntax error, say); within a stage, errors
// are collected and reported together. Also the token and AST dumps.
#include "frontend.hpp"

#include "eval.hpp"
#include "lexer.hpp"
#include "lower.hpp"
#include "modules.hpp"
#include "parser.hpp"
#include "resolve.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <numbers>
#include <pthread.h>

namespace shapes::front {

namespace {

std::string trim(std::string_view s) {
    size_t b = s.find_first_not_of(" \t\r\n");
    if (b == std::string_view::npos) return "";
    size_t e = s.find_last_not_of(" \t\r\n");
    return std::string(s.substr(b, e - b + 1));
}

// A number literal as the lexer reads it, with an optional leading '-':
// -?digits(.digits)?([eE][+-]?digits)?(deg)?
bool parse_number(const std::string& text, double& out) {
    size_t i = 0, n = text.size();
    auto digits = [&] {
        size_t start = i;
        while (i < n && text[i] >= '0' && text[i] <= '9') ++i;
        return i > start;
    };
    if (i < n && text[i] == '-') ++i;
    if (!digits()) return false;
    if (i < n && text[i] == '.' && !(++i, digits())) return false;
    if (i < n && (text[i] == 'e' || text[i] == 'E')) {
        ++i;
        if (i < n && (text[i] == '+' || text[i] == '-')) ++i;
        if (!digits()) return false;
    }
    size_t end = i;
    bool deg = text.compare(i, std::string::npos, "deg") == 0;
    if (!deg && i != n) return false;
    out = std::strtod(text.substr(0, end).c_str(), nullptr);
    if (deg) out *= std::numbers::pi / 180.0;
    return std::isfinite(out);
}

// A -D value: a number, true/false, or a tuple "(1, 2)" / "(1,2,3)".
bool parse_define_value(const std::string& raw, ir::Graph& graph, Value& out) {
    std::string text = trim(raw);
    if (text == "true" || text == "false") {
        out = Value::of_bool(text == "true");
        return true;
    }
    double x;
    if (parse_number(text, x)) {
        out = Value::scalar(graph.constant(x));
        return true;
    }
    if (text.size() < 2 || text.front() != '(' || text.back() != ')') return false;
    std::array<ir::NodeId, 3> comps{ir::kNoNode, ir::kNoNode, ir::kNoNode};
    std::string_view inner(text);
    inner = inner.substr(1, inner.size() - 2);
    int n = 0;
    for (;;) {
        size_t comma = inner.find(',');
        if (n == 3 || !parse_number(trim(inner.substr(0, comma)), x)) return false;
        comps[n++] = graph.constant(x);
        if (comma == std::string_view::npos) break;
        inner = inner.substr(comma + 1);
    }
    if (n < 2) return false;
    out = Value::vec(n, comps);
    return true;
}

// Registers the -D overrides with the evaluator; reports unknown names, bad
// values and (by evaluating the params) type mismatches.
void apply_defines(const Program& program, const Options& options, Diagnostics& diags,
                   ir::Graph& graph, Evaluator& ev) {
    if (options.defines.empty()) return;
    std::string text;
    for (const auto& [name, value] : options.defines) text += name + "=" + value + "\n";
    int file = diags.add_file("<command-line>", text);
    std::vector<const Decl*> params;
    std::vector<std::string> param_names;
    for (const auto& m : program.modules)
        for (const DeclPtr& d : m->decls)
            if (d->kind == DeclKind::Param) {
                params.push_back(d.get());
                param_names.push_back(d->name);
            }
    std::vector<const Decl*> overridden;
    int line = 1;
    for (const auto& [name, raw] : options.defines) {
        Loc name_loc{file, line, 1, static_cast<int>(std::max<size_t>(1, name.size()))};
        Loc value_loc{file, line, static_cast<int>(name.size()) + 2,
                      static_cast<int>(std::max<size_t>(1, raw.size()))};
        ++line;
        std::vector<const Decl*> targets;
        for (const Decl* p : params)
            if (p->name == name) targets.push_back(p);
        if (targets.empty()) {
            diags.error(Code::E0306, name_loc, {name, did_you_mean(name, param_names)});
            continue;
        }
        Value v;
        if (!parse_define_value(raw, graph, v)) {
            diags.error(Code::E0311, value_loc, {name, raw});
            continue;
        }
        for (const Decl* p : targets) {
            ev.set_override(p, v, value_loc);
            overridden.push_back(p);
        }
    }
    for (const Decl* p : overridden) ev.global(*p);
}

// Runs `fn` on a thread whose stack is sized for the evaluator's recursion,
// which Options::max_eval_depth bounds: 16 KiB per level, several times what
// one level takes even in a sanitizer build (about 2.6 KiB with GCC's ASan),
// and at least 8 MiB for the parser and resolver. The stack is reserved, not
// committed: only the pages it touches cost memory.
void run_on_big_stack(const Options& options, const std::function<void()>& fn) {
    const size_t depth = static_cast<size_t>(std::clamp(options.max_eval_depth, 0, 1 << 16));
    const size_t kStackBytes = std::max<size_t>(size_t{8} << 20, depth << 14); // at most 1 GiB
    struct Job {
        const std::function<void()>* fn;
        std::exception_ptr error;
    } job{&fn, nullptr};
    auto trampoline = [](void* arg) -> void* {
        Job* j = static_cast<Job*>(arg);
        try {
            (*j->fn)();
        } catch (...) {
            j->error = std::current_exception();
        }
        return nullptr;
    };
    pthread_attr_t attr;
    pthread_t thread;
    bool started = pthread_attr_init(&attr) == 0 &&
                   pthread_attr_setstacksize(&attr, kStackBytes) == 0 &&
                   pthread_create(&thread, &attr, trampoline, &job) == 0;
    pthread_attr_destroy(&attr);
    if (!started) {
        fn(); // no thread: the caller's stack will have to do
        return;
    }
    pthread_join(thread, nullptr);
    if (job.error) std::rethrow_exception(job.error);
}

bool compile_stages(const std::string& name, std::string_view text, const Options& options,
                    ir::Scene& scene, Diagnostics& diags) {
    const size_t errors_before = diags.error_count();
    auto failed = [&] { return diags.error_count() > errors_before; };
    Program program;
    load_program(name, text, options, diags, program);
    if (program.incomplete) return false;
    resolve_program(program, diags);
    if (failed()) return false;
    Evaluator ev(scene.graph, diags, options);
    try {
        apply_defines(program, options, diags, scene.graph, ev);
        // Every value of the root file is evaluated, used or not, so its
        // errors are reported; only objects reach the scene.
        for (const DeclPtr& d : program.root->decls) {
            if (d->kind == DeclKind::Import || d->kind == DeclKind::Fn) continue;
            Value v = ev.global(*d);
            if (d->kind != DeclKind::Object || v.is_error()) continue;
            if (v.type != Type::Solid && v.type != Type::Csg) {
                diags.error(Code::E0401, d->loc,
                            {"object '" + d->name + "'", "solid or csg", type_text(v.type)});
                continue;
            }
            if (!failed()) lower_object(d->name, v, ev.source_loc(d->loc), scene);
        }
    } catch (Evaluator::Abort&) {
        return false;
    }
    return !failed();
}

} // namespace

bool compile_source(const std::string& name, std::string_view text, const Options& options,
                    ir::Scene& scene, Diagnostics& diags) {
    bool ok = false;
    run_on_big_stack(options, [&] { ok = compile_stages(name, text, options, scene, diags); });
    return ok;
}

bool compile_file(const std::string& path, const Options& options, ir::Scene& scene,
                  Diagnostics& diags) {
    std::string text, why;
    if (!read_file(path, text, why)) {
        diags.error_in(Code::E0310, path, {path, why});
        return false;
    }
    return compile_source(path, text, options, scene, diags);
}

std::string dump_tokens(const std::string& name, std::string_view text, Diagnostics& diags) {
    int file = diags.add_file(name, std::string(text));
    std::string out;
    for (const Token& t : lex(file, diags)) {
        out +=
            std::to_string(t.loc.line) + ":" + std::to_string(t.loc.col) + " " + tok_name(t.kind);
        if (t.kind == Tok::Ident || t.kind == Tok::Number) out += " " + std::string(t.text);
        if (t.kind == Tok::Number) {
            char buf[64];
            auto r = std::to_chars(buf, buf + sizeof buf, t.number);
            out += " = " + std::string(buf, r.ptr);
        }
        if (t.kind == Tok::String) out += " \"" + t.str + "\"";
        out += "\n";
    }
    return out;
}

std::string dump_ast(const std::string& name, std::string_view text, Diagnostics& diags) {
    int file = diags.add_file(name, std::string(text));
    return dump_module_ast(*parse_module(file, diags));
}

std::string dump_tokens(const std::string& name, std::string_view text) {
    Diagnostics diags;
    std::string out = dump_tokens(name, text, diags);
    return out + diags.render();
}

std::string dump_ast(const std::string& name, std::string_view text) {
    Diagnostics diags;
    std::string out = dump_ast(name, text, diags);
    return out + diags.render();
}

} // namespace shapes::front
