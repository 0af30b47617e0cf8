// Module loading and top-level scopes; see modules.hpp for the search rules
// and the invariants.
#include "modules.hpp"

#include "parser.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace shapes::front {

namespace fs = std::filesystem;

std::string stdlib_dir(const Options& options) {
#ifdef SHAPES_STDLIB_DIR
    if (options.stdlib_dir.empty()) return SHAPES_STDLIB_DIR;
#endif
    return options.stdlib_dir;
}

bool read_file(const std::string& path, std::string& text, std::string& error) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        error = "it is a directory";
        return false;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        error = std::strerror(errno);
        return false;
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
    return true;
}

namespace {

std::string canonical_key(const std::string& path) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::path(path), ec);
    if (ec) p = fs::absolute(fs::path(path), ec).lexically_normal();
    return p.string();
}

bool is_file(const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec);
}

class Loader {
  public:
    Loader(const Options& options, Diagnostics& diags, Program& program)
        : options_(options), diags_(diags), program_(program) {}

    Module* load(const std::string& path, const std::string& key, std::string text) {
        int file = diags_.add_file(path, std::move(text));
        size_t before = diags_.error_count();
        std::unique_ptr<Module> owned = parse_module(file, diags_);
        if (diags_.error_count() > before) program_.incomplete = true;
        Module* m = owned.get();
        m->key = key;
        by_key_[key] = m;
        stack_.push_back(m);
        declare_own_names(*m);
        for (const DeclPtr& d : m->decls)
            if (d->kind == DeclKind::Import) import(*m, *d);
        stack_.pop_back();
        program_.modules.push_back(std::move(owned));
        return m;
    }

  private:
    void declare_own_names(Module& m) {
        for (const DeclPtr& d : m.decls) {
            if (d->kind == DeclKind::Import) continue;
            auto [it, fresh] = m.scope.emplace(d->name, d.get());
            if (!fresh) {
                const Loc& first = it->second->loc;
                diags_.error(
                    Code::E0302, d->loc,
                    {d->name, " (first defined at line " + std::to_string(first.line) + ")"});
            } else {
                own_.emplace(&m, d->name);
            }
        }
    }

    // Finds the file an import names; "" (with an error reported) if none.
    std::string find(const Module& from, const Decl& d, std::string& shown) {
        std::vector<fs::path> dirs;
        fs::path rel;
        if (d.is_file_import) {
            shown = "file '" + d.file_path + "'";
            if (!options_.allow_file_imports) {
                diags_.error(Code::E0312, d.loc, {d.file_path});
                return "";
            }
            rel = fs::path(d.file_path);
            if (rel.is_absolute()) {
                if (is_file(rel)) return rel.lexically_normal().string();
                diags_.error(Code::E0303, d.loc, {shown, "(absolute path)"});
                return "";
            }
            dirs.push_back(fs::path(from.path).parent_path());
        } else {
            std::string dotted;
            for (const std::string& part : d.module_path) {
                rel /= part;
                dotted += (dotted.empty() ? "" : ".") + part;
            }
            rel += ".shape";
            shown = "module '" + dotted + "'";
            dirs.push_back(fs::path(stdlib_dir(options_)));
        }
        if (options_.allow_file_imports)
            for (const std::string& dir : options_.include_dirs) dirs.push_back(fs::path(dir));
        std::string looked;
        for (const fs::path& dir : dirs) {
            fs::path candidate = (dir / rel).lexically_normal();
            if (is_file(candidate)) return candidate.string();
            looked += (looked.empty() ? "" : ", ") + candidate.string();
        }
        diags_.error(Code::E0303, d.loc, {shown, looked});
        return "";
    }

    void import(Module& m, const Decl& d) {
        std::string shown;
        std::string path = find(m, d, shown);
        if (path.empty()) {
            program_.incomplete = true;
            return;
        }
        std::string key = canonical_key(path);
        Module* dep = nullptr;
        for (size_t i = 0; i < stack_.size(); ++i) {
            if (stack_[i]->key != key) continue;
            std::string chain;
            for (size_t j = i; j < stack_.size(); ++j) chain += stack_[j]->path + " -> ";
            chain += stack_[i]->path;
            diags_.error(Code::E0304, d.loc, {chain});
            program_.incomplete = true;
            return;
        }
        if (auto it = by_key_.find(key); it != by_key_.end()) {
            dep = it->second;
        } else {
            std::string text, why;
            if (!read_file(path, text, why)) {
                diags_.error(Code::E0310, d.loc, {path, why});
                program_.incomplete = true;
                return;
            }
            dep = load(path, key, std::move(text));
        }
        // A module exports its scope, except the names beginning with `_`.
        auto exported = [](const std::string& name) { return name.empty() || name[0] != '_'; };
        if (!d.selective) {
            for (const auto& [name, decl] : dep->scope)
                if (exported(name)) bring(m, d, name, decl);
            return;
        }
        for (const ImportName& n : d.names) {
            auto it = dep->scope.find(n.name);
            if (it == dep->scope.end() || !exported(n.name)) {
                std::vector<std::string> names;
                for (const auto& entry : dep->scope)
                    if (exported(entry.first)) names.push_back(entry.first);
                diags_.error(Code::E0307, n.loc, {dep->path, n.name, did_you_mean(n.name, names)});
                continue;
            }
            bring(m, d, n.name, it->second);
        }
    }

    void bring(Module& m, const Decl& import, const std::string& name, const Decl* decl) {
        if (own_.count({&m, name})) return; // an own declaration shadows an import
        auto [it, fresh] = m.scope.emplace(name, decl);
        if (fresh || it->second == decl) return;
        diags_.error(Code::E0308, import.loc, {name, it->second->module->path, decl->module->path});
    }

    const Options& options_;
    Diagnostics& diags_;
    Program& program_;
    std::map<std::string, Module*> by_key_;
    std::vector<Module*> stack_;
    std::set<std::pair<const Module*, std::string>> own_;
};

} // namespace

void load_program(const std::string& name, std::string_view text, const Options& options,
                  Diagnostics& diags, Program& program) {
    Loader loader(options, diags, program);
    program.root = loader.load(name, canonical_key(name), std::string(text));
}

} // namespace shapes::front
