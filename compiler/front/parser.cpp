// Recursive-descent parser for Shapes. Grammar (EBNF; `{}` repeats, `[]` is
// optional; a trailing comma is allowed in every comma-separated list):
//
//   module    = { decl | ";" } ;
//   decl      = "import" ( modpath | string ) [ "(" ident { "," ident } ")" ] ";"
//             | ("const" | "let" | "param") ident [ ":" type ] "=" expr ";"
//             | "fn" ident "(" [ param { "," param } ] ")" [ "->" type ] block
//             | "object" ident "=" expr ";" ;
//   modpath   = ident { "." ident } ;
//   param     = ident [ ":" type ] [ "=" expr ] ;
//   type      = "float" | "bool" | "vec2" | "vec3" | "list" | "profile" | "patch"
//             | "solid" | "csg" | "fn" [ "(" [ type { "," type } ] ")" [ "->" type ] ] ;
//   expr      = binary ;                       precedence, lowest first:
//               |>   ||   &&   == !=   < <= > >=   + -   * /
//   pipe      : lhs "|>" postfix   (postfix a call: the call gets lhs first)
//   unary     = ("-" | "!") unary | postfix ;
//   postfix   = primary { "(" args ")" | "[" expr "]" | "." ident } ;
//   args      = [ arg { "," arg } ] ;  arg = [ ident ":" ] expr ;
//   primary   = number | "true" | "false" | ident | "(" expr ")"
//             | "(" expr "," expr [ "," expr ] ")" | "[" [ expr { "," expr } ] "]"
//             | "[" "for" clause { "," clause } ":" expr "]" | block
//             | "if" expr block "else" ( block | if ) | lambda | patch ;
//   clause    = ident "in" expr [ (".." | "..=") expr ] ;
//   block     = "{" { ("let" | "const") ident [ ":" type ] "=" expr ";" } expr "}" ;
//   lambda    = ( "|" [ ident [ ":" type ] { "," ... } ] "|" | "||" ) expr ;
//   patch     = "patch" "(" pparam "," pparam [ "," ] ")" "{" { item } "}" ;
//   pparam    = ident "in" "[" expr "," expr "]" [ "periodic" ] ;
//   item      = ("let" | "const") ident [ ":" type ] "=" expr ";" | ident ":" expr ( "," | &"}" ) ;
//               (lets and fields in any order; a let is visible to the items after it)
//
// Error recovery: a syntax error is reported once and abandons the current
// declaration (an exception to the top-level loop); the parser then skips to
// the `;` that ends it, or to the next declaration keyword, and goes on, so
// one run reports the syntax errors of every declaration.
#include "parser.hpp"

#include <string_view>

namespace shapes::front {

namespace {

struct Abort {};

Loc span(Loc first, Loc last) {
    if (first.file == last.file && first.line == last.line && last.col >= first.col)
        first.len = last.col + last.len - first.col;
    return first;
}

bool is_decl_keyword(Tok k) {
    return k == Tok::KwImport || k == Tok::KwConst || k == Tok::KwLet || k == Tok::KwParam ||
           k == Tok::KwFn || k == Tok::KwObject;
}

int precedence(Tok k) {
    switch (k) {
    case Tok::Pipe:
        return 1;
    case Tok::OrOr:
        return 2;
    case Tok::AndAnd:
        return 3;
    case Tok::EqEq:
    case Tok::NotEq:
        return 4;
    case Tok::Lt:
    case Tok::Le:
    case Tok::Gt:
    case Tok::Ge:
        return 5;
    case Tok::Plus:
    case Tok::Minus:
        return 6;
    case Tok::Star:
    case Tok::Slash:
        return 7;
    default:
        return 0;
    }
}

class Parser {
  public:
    Parser(int file, Diagnostics& diags) : diags_(diags) {
        size_t before = diags.error_count();
        toks_ = lex(file, diags);
        lex_failed_ = diags.error_count() > before;
    }

    // A file with lexical errors is not parsed: its syntax errors would mostly
    // be echoes of the lexical ones.
    std::unique_ptr<Module> module() {
        auto m = std::make_unique<Module>();
        if (lex_failed_) return m;
        while (!at(Tok::Eof)) {
            if (accept(Tok::Semi)) continue;
            size_t start = pos_;
            try {
                m->decls.push_back(decl());
            } catch (Abort&) {
                synchronize(start);
            }
        }
        return m;
    }

    ExprPtr whole_expression() {
        if (lex_failed_) return nullptr;
        try {
            ExprPtr e = expr();
            if (!at(Tok::Eof)) fail_expected("the end of the value");
            return e;
        } catch (Abort&) {
            return nullptr;
        }
    }

  private:
    // ---- tokens ----
    const Token& peek(size_t k = 0) const {
        size_t i = pos_ + k;
        return i < toks_.size() ? toks_[i] : toks_.back();
    }
    bool at(Tok k) const { return peek().kind == k; }
    const Token& prev() const { return toks_[pos_ > 0 ? pos_ - 1 : 0]; }
    const Token& take() {
        const Token& t = toks_[pos_];
        if (pos_ + 1 < toks_.size()) ++pos_;
        return t;
    }
    bool accept(Tok k) {
        if (!at(k)) return false;
        take();
        return true;
    }
    // A missing token is reported where it should have been: right after the
    // previous token when the next one is on a later line (a missing `;`).
    [[noreturn]] void fail_expected(std::string_view what) {
        Loc at = peek().loc;
        if (pos_ > 0 && at.line > prev().loc.line) {
            at = prev().loc;
            at.col += at.len;
            at.len = 1;
        }
        diags_.error(Code::E0201, at, {what, describe(peek())});
        throw Abort{};
    }
    const Token& expect(Tok k, std::string_view what = {}) {
        if (!at(k)) {
            std::string w =
                what.empty() ? "'" + std::string(tok_spelling(k)) + "'" : std::string(what);
            fail_expected(w);
        }
        return take();
    }
    std::string ident(std::string_view what, Loc* loc = nullptr) {
        const Token& t = expect(Tok::Ident, what);
        if (loc) *loc = t.loc;
        return std::string(t.text);
    }

    // Skips the rest of a broken declaration; see the file comment.
    void synchronize(size_t start) {
        int depth = 0;
        for (size_t i = start; i < pos_; ++i) {
            if (toks_[i].kind == Tok::LBrace) ++depth;
            if (toks_[i].kind == Tok::RBrace) --depth;
        }
        if (pos_ == start) take(); // always make progress
        while (!at(Tok::Eof)) {
            const Token& t = peek();
            bool first_on_line = prev().loc.line < t.loc.line;
            if (is_decl_keyword(t.kind) &&
                (depth <= 0 || (first_on_line && t.kind != Tok::KwLet && t.loc.col == 1)))
                return;
            take();
            if (t.kind == Tok::LBrace) ++depth;
            if (t.kind == Tok::RBrace && --depth == 0) return;
            if (t.kind == Tok::Semi && depth <= 0) return;
        }
    }

    // ---- nesting guard ----
    struct Nest {
        Parser& p;
        explicit Nest(Parser& parser, int extra = 0) : p(parser) {
            if (++p.depth_ + extra > kMaxNesting) {
                p.diags_.error(Code::E0204, p.peek().loc, {std::to_string(kMaxNesting)});
                throw Abort{};
            }
        }
        ~Nest() { --p.depth_; }
    };

    // ---- declarations ----
    DeclPtr decl() {
        switch (peek().kind) {
        case Tok::KwImport:
            return import_decl();
        case Tok::KwConst:
            return binding_decl(DeclKind::Const);
        case Tok::KwLet:
            return binding_decl(DeclKind::Let);
        case Tok::KwParam:
            return binding_decl(DeclKind::Param);
        case Tok::KwFn:
            return fn_decl();
        case Tok::KwObject:
            return binding_decl(DeclKind::Object);
        default:
            diags_.error(Code::E0203, peek().loc, {describe(peek())});
            throw Abort{};
        }
    }

    DeclPtr import_decl() {
        take();
        auto d = std::make_unique<Decl>(DeclKind::Import, peek().loc);
        if (at(Tok::String)) {
            d->is_file_import = true;
            d->file_path = take().str;
        } else {
            Loc first = peek().loc;
            d->module_path.push_back(ident("a module name or a file path string"));
            while (accept(Tok::Dot)) d->module_path.push_back(ident("a module name"));
            d->loc = span(first, prev().loc);
        }
        if (accept(Tok::LParen)) {
            d->selective = true;
            do {
                if (at(Tok::RParen)) break;
                ImportName n;
                n.name = ident("a name to import", &n.loc);
                d->names.push_back(std::move(n));
            } while (accept(Tok::Comma));
            expect(Tok::RParen);
        }
        expect(Tok::Semi);
        return d;
    }

    DeclPtr binding_decl(DeclKind kind) {
        take();
        Loc loc;
        std::string name = ident("a name", &loc);
        auto d = std::make_unique<Decl>(kind, loc);
        d->name = std::move(name);
        if (kind != DeclKind::Object && accept(Tok::Colon)) d->type = type();
        expect(Tok::Assign);
        d->value = expr();
        expect(Tok::Semi);
        return d;
    }

    DeclPtr fn_decl() {
        take();
        Loc loc;
        std::string name = ident("a function name", &loc);
        auto d = std::make_unique<Decl>(DeclKind::Fn, loc);
        d->name = std::move(name);
        expect(Tok::LParen);
        while (!at(Tok::RParen)) {
            Param p;
            p.name = ident("a parameter name", &p.loc);
            if (accept(Tok::Colon)) p.type = type();
            if (accept(Tok::Assign)) p.default_value = expr();
            d->params.push_back(std::move(p));
            if (!accept(Tok::Comma)) break;
        }
        expect(Tok::RParen, "',' or ')'");
        bool defaulted = false;
        for (const Param& p : d->params) {
            if (defaulted && !p.default_value) diags_.error(Code::E0211, p.loc, {p.name});
            defaulted |= p.default_value != nullptr;
        }
        if (accept(Tok::Arrow)) d->type = type();
        d->value = block();
        return d;
    }

    TypeName type() {
        if (accept(Tok::KwPatch)) return TypeName::Patch;
        if (accept(Tok::KwFn)) {
            // The signature is documentation: a fn value is checked when called.
            if (accept(Tok::LParen)) {
                while (!at(Tok::RParen)) {
                    type();
                    if (!accept(Tok::Comma)) break;
                }
                expect(Tok::RParen);
                if (accept(Tok::Arrow)) type();
            }
            return TypeName::Fn;
        }
        const Token& t = expect(Tok::Ident, "a type");
#define T(type_enum, spelling)                                                                     \
    if (t.text == spelling && TypeName::type_enum != TypeName::Any) return TypeName::type_enum;
        SHAPES_TYPES(T)
#undef T
        diags_.error(Code::E0209, t.loc, {t.text});
        return TypeName::Any;
    }

    // ---- expressions ----
    ExprPtr expr() {
        Nest nest(*this);
        return binary(1);
    }

    ExprPtr binary(int min_prec) {
        ExprPtr lhs = unary();
        Loc first = lhs->loc;
        int chain = 0;
        for (;;) {
            int prec = precedence(peek().kind);
            if (prec == 0 || prec < min_prec) break;
            Nest nest(*this, ++chain);
            const Token& op = take();
            if (op.kind == Tok::Pipe) {
                ExprPtr rhs = postfix();
                lhs = pipe(std::move(lhs), std::move(rhs), first);
                continue;
            }
            ExprPtr rhs = binary(prec + 1);
            auto e = std::make_unique<Expr>(ExprKind::Binary, span(first, prev().loc));
            e->op = op.kind;
            e->a = std::move(lhs);
            e->b = std::move(rhs);
            lhs = std::move(e);
        }
        return lhs;
    }

    // `a |> f(b)` is `f(a, b)`; `a |> f` is `f(a)`.
    ExprPtr pipe(ExprPtr lhs, ExprPtr rhs, Loc first) {
        if (rhs->kind != ExprKind::Call) {
            auto call = std::make_unique<Expr>(ExprKind::Call, rhs->loc);
            call->a = std::move(rhs);
            rhs = std::move(call);
        }
        rhs->arg_locs.insert(rhs->arg_locs.begin(), lhs->loc);
        rhs->arg_names.insert(rhs->arg_names.begin(), "");
        rhs->items.insert(rhs->items.begin(), std::move(lhs));
        rhs->piped = true;
        rhs->loc = span(first, prev().loc);
        return rhs;
    }

    ExprPtr unary() {
        if (at(Tok::Minus) || at(Tok::Bang)) {
            Nest nest(*this);
            const Token& op = take();
            Loc loc = op.loc;
            ExprPtr operand = unary();
            auto e = std::make_unique<Expr>(ExprKind::Unary, span(loc, prev().loc));
            e->op = op.kind;
            e->a = std::move(operand);
            return e;
        }
        return postfix();
    }

    ExprPtr postfix() {
        ExprPtr e = primary();
        Loc first = e->loc;
        int chain = 0;
        for (;;) {
            if (!at(Tok::LParen) && !at(Tok::LBracket) && !at(Tok::Dot)) break;
            Nest nest(*this, ++chain);
            if (accept(Tok::LParen)) {
                auto call = std::make_unique<Expr>(ExprKind::Call, first);
                call->a = std::move(e);
                arguments(*call);
                call->loc = span(first, prev().loc);
                e = std::move(call);
            } else if (accept(Tok::LBracket)) {
                auto index = std::make_unique<Expr>(ExprKind::Index, first);
                index->a = std::move(e);
                index->b = expr();
                expect(Tok::RBracket);
                index->loc = span(first, prev().loc);
                e = std::move(index);
            } else {
                take();
                auto member = std::make_unique<Expr>(ExprKind::Member, first);
                member->a = std::move(e);
                member->name = ident("a component name such as x or xy");
                member->loc = span(first, prev().loc);
                e = std::move(member);
            }
        }
        return e;
    }

    void arguments(Expr& call) {
        bool named = false;
        while (!at(Tok::RParen)) {
            Loc loc = peek().loc;
            std::string name;
            if (at(Tok::Ident) && peek(1).kind == Tok::Colon) {
                name = std::string(take().text);
                take();
                named = true;
            } else if (named) {
                diags_.error(Code::E0210, loc);
            }
            call.items.push_back(expr());
            call.arg_names.push_back(std::move(name));
            call.arg_locs.push_back(loc);
            if (!accept(Tok::Comma)) break;
        }
        expect(Tok::RParen, "',' or ')'");
    }

    ExprPtr primary() {
        const Token& t = peek();
        switch (t.kind) {
        case Tok::Number: {
            take();
            auto e = std::make_unique<Expr>(ExprKind::Number, t.loc);
            e->number = t.number;
            return e;
        }
        case Tok::KwTrue:
        case Tok::KwFalse: {
            take();
            auto e = std::make_unique<Expr>(ExprKind::Bool, t.loc);
            e->boolean = t.kind == Tok::KwTrue;
            return e;
        }
        case Tok::Ident: {
            take();
            auto e = std::make_unique<Expr>(ExprKind::Name, t.loc);
            e->name = std::string(t.text);
            return e;
        }
        case Tok::LParen:
            return paren();
        case Tok::LBracket:
            return peek(1).kind == Tok::KwFor ? comprehension() : list();
        case Tok::LBrace:
            return block();
        case Tok::KwIf:
            return if_expr();
        case Tok::Bar:
        case Tok::OrOr:
            return lambda();
        case Tok::KwPatch:
            return patch();
        case Tok::String:
            diags_.error(Code::E0208, t.loc);
            throw Abort{};
        default:
            diags_.error(Code::E0202, t.loc, {describe(t)});
            throw Abort{};
        }
    }

    ExprPtr paren() {
        Loc first = take().loc;
        std::vector<ExprPtr> items;
        bool trailing_comma = false;
        do {
            if (at(Tok::RParen) && !items.empty()) {
                trailing_comma = true;
                break;
            }
            items.push_back(expr());
        } while (accept(Tok::Comma));
        expect(Tok::RParen, "',' or ')'");
        if (items.size() == 1 && !trailing_comma) return std::move(items[0]);
        auto e = std::make_unique<Expr>(ExprKind::Tuple, span(first, prev().loc));
        if (items.size() < 2 || items.size() > 3)
            diags_.error(Code::E0205, e->loc, {std::to_string(items.size())});
        while (items.size() < 2) items.push_back(std::make_unique<Expr>(ExprKind::Number, e->loc));
        while (items.size() > 3) items.pop_back();
        e->items = std::move(items);
        return e;
    }

    ExprPtr list() {
        Loc first = take().loc;
        auto e = std::make_unique<Expr>(ExprKind::List, first);
        while (!at(Tok::RBracket)) {
            e->items.push_back(expr());
            if (!accept(Tok::Comma)) break;
        }
        expect(Tok::RBracket, "',' or ']'");
        e->loc = span(first, prev().loc);
        return e;
    }

    ExprPtr comprehension() {
        Loc first = take().loc;
        take(); // for
        auto e = std::make_unique<Expr>(ExprKind::Comprehension, first);
        do {
            ForClause c;
            c.var = ident("a loop variable", &c.loc);
            expect(Tok::KwIn);
            c.lo = expr();
            if (at(Tok::DotDot) || at(Tok::DotDotEq)) {
                c.inclusive = take().kind == Tok::DotDotEq;
                c.hi = expr();
            }
            e->clauses.push_back(std::move(c));
        } while (accept(Tok::Comma));
        expect(Tok::Colon, "':' before the list element");
        e->a = expr();
        expect(Tok::RBracket);
        e->loc = span(first, prev().loc);
        return e;
    }

    LetStmt let_stmt() {
        take(); // let or const
        LetStmt s;
        s.name = ident("a name", &s.loc);
        if (accept(Tok::Colon)) s.type = type();
        expect(Tok::Assign);
        s.value = expr();
        expect(Tok::Semi);
        return s;
    }

    ExprPtr block() {
        Loc first = expect(Tok::LBrace).loc;
        auto e = std::make_unique<Expr>(ExprKind::Block, first);
        while (at(Tok::KwLet) || at(Tok::KwConst)) e->lets.push_back(let_stmt());
        if (at(Tok::RBrace)) {
            diags_.error(Code::E0207, peek().loc);
            throw Abort{};
        }
        e->a = expr();
        expect(Tok::RBrace, "'}' (a block ends with its one result expression)");
        e->loc = span(first, prev().loc);
        return e;
    }

    ExprPtr if_expr() {
        Nest nest(*this);
        Loc first = take().loc;
        auto e = std::make_unique<Expr>(ExprKind::If, first);
        e->a = expr();
        e->b = block();
        expect(Tok::KwElse, "'else' (an if expression needs an else branch)");
        e->c = at(Tok::KwIf) ? if_expr() : block();
        e->loc = span(first, prev().loc);
        return e;
    }

    ExprPtr lambda() {
        Loc first = peek().loc;
        auto e = std::make_unique<Expr>(ExprKind::Lambda, first);
        if (!accept(Tok::OrOr)) {
            take();
            while (!at(Tok::Bar)) {
                Param p;
                p.name = ident("a parameter name", &p.loc);
                if (accept(Tok::Colon)) p.type = type();
                e->params.push_back(std::move(p));
                if (!accept(Tok::Comma)) break;
            }
            expect(Tok::Bar, "',' or '|'");
        }
        e->loc = span(first, prev().loc);
        e->a = expr();
        return e;
    }

    ExprPtr patch() {
        Loc first = take().loc;
        auto e = std::make_unique<Expr>(ExprKind::Patch, first);
        expect(Tok::LParen);
        while (!at(Tok::RParen)) {
            PatchParam p;
            p.name = ident("a patch parameter name", &p.loc);
            expect(Tok::KwIn);
            expect(Tok::LBracket);
            p.lo = expr();
            expect(Tok::Comma);
            p.hi = expr();
            expect(Tok::RBracket);
            if (at(Tok::Ident) && peek().text == "periodic") {
                take();
                p.periodic = true;
            }
            e->patch_params.push_back(std::move(p));
            if (!accept(Tok::Comma)) break;
        }
        expect(Tok::RParen, "',' or ')'");
        Loc header = span(first, prev().loc);
        if (e->patch_params.size() != 2)
            diags_.error(Code::E0206, header, {std::to_string(e->patch_params.size())});
        expect(Tok::LBrace);
        while (!at(Tok::RBrace)) {
            PatchItem item;
            if (at(Tok::KwLet) || at(Tok::KwConst)) {
                LetStmt s = let_stmt();
                item.is_let = true;
                item.name = std::move(s.name);
                item.loc = s.loc;
                item.type = s.type;
                item.value = std::move(s.value);
                e->patch_items.push_back(std::move(item));
                continue;
            }
            item.name = ident("a field name such as position", &item.loc);
            expect(Tok::Colon);
            item.value = expr();
            e->patch_items.push_back(std::move(item));
            if (!accept(Tok::Comma) && !at(Tok::RBrace)) fail_expected("',' or '}'");
        }
        expect(Tok::RBrace);
        e->loc = header;
        return e;
    }

    Diagnostics& diags_;
    std::vector<Token> toks_;
    size_t pos_ = 0;
    int depth_ = 0;
    bool lex_failed_ = false;
};

} // namespace

std::unique_ptr<Module> parse_module(int file, Diagnostics& diags) {
    auto m = Parser(file, diags).module();
    m->file = file;
    m->path = diags.file_name(file);
    for (auto& d : m->decls) d->module = m.get();
    return m;
}

ExprPtr parse_expression(int file, Diagnostics& diags) {
    return Parser(file, diags).whole_expression();
}

} // namespace shapes::front
