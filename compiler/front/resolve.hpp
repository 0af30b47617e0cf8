// Name resolution, and the checks that need no evaluation.
//
// Every name in every declaration of every loaded module is resolved, whether
// or not it is ever evaluated: to a local slot (let, parameter, loop variable,
// patch parameter, lambda capture), to a top-level declaration in the
// module's scope, or to a prelude builtin; an unknown name is an error with a
// "did you mean". Locals are lexically scoped and sequential (a let sees the
// lets before it); top-level names are visible everywhere in their module.
//
// Also checked here, statically: duplicate parameters and patch fields, a
// patch without `position`, the argument lists of direct calls to top-level
// functions and builtins (count, named arguments), and recursion: any cycle
// of references between top-level functions is an error naming the chain.
#pragma once

#include "ast.hpp"
#include "diagnostics.hpp"
#include "modules.hpp"

#include <string_view>
#include <vector>

namespace shapes::front {

void resolve_program(Program& program, Diagnostics& diags);

// The parameter list a call is matched against.
struct Signature {
    std::string name;
    std::vector<std::string> params; // named parameters, in order
    std::vector<bool> has_default;
    int min_args = 0;
    int max_args = 0; // -1: variadic (positional arguments only)
};
Signature signature_of(const Decl& fn);
Signature signature_of_lambda(const Expr& lambda);
Signature signature_of_builtin(int id);

// The arguments of one call: names[i] is "" for a positional argument; locs[i]
// is where argument i starts; `loc` is the whole call.
struct ArgShape {
    const std::vector<std::string>& names;
    const std::vector<Loc>& locs;
    Loc loc;
};

// Maps argument i to the parameter it binds (param_of_arg[i]; for a variadic
// function, its position). Reports E0403..E0406 and returns false on a
// mismatch. Parameters no argument binds must then use their defaults.
bool match_arguments(const Signature& sig, const ArgShape& args, Diagnostics& diags,
                     std::vector<int>& param_of_arg);

} // namespace shapes::front
