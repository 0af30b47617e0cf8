// The prelude table (builtins.def): constants and intrinsic functions that
// every module sees unless it defines or imports a name of its own. The
// intrinsics themselves are implemented in builtins.cpp, on the evaluator.
#pragma once

#include <string_view>

namespace shapes::front {

enum class BuiltinId : uint8_t {
#define BUILTIN(id, name, min_args, max_args, params) id,
#include "builtins.def"
};

struct BuiltinInfo {
    const char* name;
    int min_args; // -1: a constant
    int max_args; // -1: variadic
    const char* params;
};

int builtin_count();
const BuiltinInfo& builtin_info(int id);
int find_builtin(std::string_view name); // -1 if there is none

} // namespace shapes::front
