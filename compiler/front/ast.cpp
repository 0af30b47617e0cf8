// The printable form of the AST (--dump=ast): one s-expression per node, a
// leaf (number, bool, name) on its parent's line and every other child on its
// own line, indented by two. Numbers are printed in their shortest round-trip
// form, so the dump is deterministic and exact.
#include "ast.hpp"

#include <charconv>

namespace shapes::front {

namespace {

const char* const kTypeText[] = {
#define T(name, text) text,
    SHAPES_TYPES(T)
#undef T
};

std::string number_text(double v) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

class Printer {
  public:
    std::string out;
    bool compact = false; // everything on one line

    void expr(const Expr& e, int indent) {
        switch (e.kind) {
        case ExprKind::Number:
            out += number_text(e.number);
            return;
        case ExprKind::Bool:
            out += e.boolean ? "true" : "false";
            return;
        case ExprKind::Name:
            out += e.name;
            return;
        case ExprKind::Tuple:
            open("tuple");
            for (const auto& item : e.items) child(*item, indent);
            break;
        case ExprKind::List:
            open("list");
            for (const auto& item : e.items) child(*item, indent);
            break;
        case ExprKind::Comprehension:
            open("for");
            for (const ForClause& c : e.clauses) {
                line(indent + 2);
                out += "(" + c.var + (c.hi ? (c.inclusive ? " ..= " : " .. ") : " in ");
                emit(*c.lo, indent + 4);
                if (c.hi) {
                    out += " ";
                    emit(*c.hi, indent + 4);
                }
                out += ")";
            }
            child(*e.a, indent);
            break;
        case ExprKind::Unary:
            open(tok_spelling(e.op));
            child(*e.a, indent);
            break;
        case ExprKind::Binary:
            open(tok_spelling(e.op));
            child(*e.a, indent);
            child(*e.b, indent);
            break;
        case ExprKind::Call:
            open(e.piped ? "call|>" : "call");
            child(*e.a, indent);
            for (size_t i = 0; i < e.items.size(); ++i) {
                if (e.arg_names[i].empty()) {
                    child(*e.items[i], indent);
                } else {
                    line(indent + 2);
                    out += e.arg_names[i] + ": ";
                    emit(*e.items[i], indent + 2);
                }
            }
            break;
        case ExprKind::Index:
            open("index");
            child(*e.a, indent);
            child(*e.b, indent);
            break;
        case ExprKind::Member:
            open("." + e.name);
            child(*e.a, indent);
            break;
        case ExprKind::If:
            open("if");
            child(*e.a, indent);
            child(*e.b, indent);
            child(*e.c, indent);
            break;
        case ExprKind::Block:
            open("block");
            lets(e.lets, indent);
            child(*e.a, indent);
            break;
        case ExprKind::Lambda:
            open("lambda");
            params(e.params, indent);
            child(*e.a, indent);
            break;
        case ExprKind::Patch:
            open("patch");
            for (const PatchParam& p : e.patch_params) {
                line(indent + 2);
                out += "(" + p.name + " in ";
                emit(*p.lo, indent + 4);
                out += " ";
                emit(*p.hi, indent + 4);
                out += p.periodic ? " periodic)" : ")";
            }
            for (const PatchItem& item : e.patch_items) {
                line(indent + 2);
                if (item.is_let) {
                    out += "(let " + item.name;
                    if (item.type != TypeName::Any)
                        out += std::string(" : ") + type_text(item.type);
                    out += " ";
                    emit(*item.value, indent + 4);
                    out += ")";
                } else {
                    out += item.name + ": ";
                    emit(*item.value, indent + 2);
                }
            }
            break;
        }
        out += ")";
    }

    void lets(const std::vector<LetStmt>& ls, int indent) {
        for (const LetStmt& s : ls) {
            line(indent + 2);
            out += "(let " + s.name;
            if (s.type != TypeName::Any) out += std::string(" : ") + type_text(s.type);
            out += " ";
            emit(*s.value, indent + 4);
            out += ")";
        }
    }

    void params(const std::vector<Param>& ps, int indent) {
        line(indent + 2);
        out += "(";
        for (size_t i = 0; i < ps.size(); ++i) {
            if (i) out += " ";
            out += "(" + ps[i].name + " " + type_text(ps[i].type);
            if (ps[i].default_value) {
                out += " = ";
                emit(*ps[i].default_value, indent + 4);
            }
            out += ")";
        }
        out += ")";
    }

    void decl(const Decl& d) {
        switch (d.kind) {
        case DeclKind::Import: {
            out += "(import ";
            if (d.is_file_import) {
                out += "\"" + d.file_path + "\"";
            } else {
                for (size_t i = 0; i < d.module_path.size(); ++i)
                    out += (i ? "." : "") + d.module_path[i];
            }
            if (d.selective) {
                out += " (";
                for (size_t i = 0; i < d.names.size(); ++i) out += (i ? " " : "") + d.names[i].name;
                out += ")";
            }
            out += ")\n";
            return;
        }
        case DeclKind::Fn:
            out += "(fn " + d.name;
            params(d.params, 0);
            line(2);
            out += std::string("-> ") + type_text(d.type);
            line(2);
            emit(*d.value, 2);
            out += ")\n";
            return;
        case DeclKind::Const:
        case DeclKind::Let:
        case DeclKind::Param:
        case DeclKind::Object:
            out += std::string("(") + decl_kind_text(d.kind) + " " + d.name;
            if (d.type != TypeName::Any) out += std::string(" : ") + type_text(d.type);
            {
                Printer one;
                one.compact = true;
                one.expr(*d.value, 0);
                size_t column =
                    out.size() - (out.rfind('\n') == std::string::npos ? 0 : out.rfind('\n') + 1);
                if (column + one.out.size() < 100) {
                    out += " " + one.out;
                } else {
                    line(2);
                    emit(*d.value, 2);
                }
            }
            out += ")\n";
            return;
        }
    }

  private:
    void open(const std::string& head) { out += "(" + head; }
    void line(int indent) {
        if (compact) {
            out += " ";
            return;
        }
        out += "\n";
        out.append(static_cast<size_t>(indent), ' ');
    }
    // An expression at the current position: on one line if it fits in 100
    // columns, else broken over lines.
    void emit(const Expr& e, int indent) {
        if (!compact) {
            Printer one;
            one.compact = true;
            one.expr(e, 0);
            if (one.out.size() + static_cast<size_t>(indent) <= 100) {
                out += one.out;
                return;
            }
        }
        expr(e, indent);
    }
    void child(const Expr& e, int indent) {
        line(indent + 2);
        emit(e, indent + 2);
    }
};

} // namespace

const char* type_text(TypeName t) {
    return kTypeText[static_cast<size_t>(t)];
}

const char* decl_kind_text(DeclKind k) {
    switch (k) {
    case DeclKind::Import:
        return "import";
    case DeclKind::Const:
        return "const";
    case DeclKind::Let:
        return "let";
    case DeclKind::Param:
        return "param";
    case DeclKind::Fn:
        return "fn";
    case DeclKind::Object:
        return "object";
    }
    return "?";
}

std::string dump_module_ast(const Module& m) {
    Printer p;
    for (const auto& d : m.decls) p.decl(*d);
    return p.out;
}

std::string dump_expr(const Expr& e) {
    Printer p;
    p.compact = true;
    p.expr(e, 0);
    return p.out;
}

} // namespace shapes::front
