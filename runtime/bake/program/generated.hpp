// What the model's two translation units (point.cpp, interval.cpp, compiled
// by `shapesc bake` against the generated headers) give the bake program's
// main (main.cpp, built once with the project).
#pragma once

#include <cstdint>

#include "shapes/bake.hpp"

namespace shapes::bake::generated {

// point.cpp
extern const char* const module_name; // the generated namespace's last component
extern const uint64_t code_hash;      // shobj::code_hash of the point header's text
// abi::fingerprint() as each translation unit saw shapes/bake.hpp and
// shapes/curve.hpp when it was compiled: main compares both with the
// library's, so that a library older than the headers is refused.
extern const uint64_t point_fingerprint;
void fill_point(Module& m); // tables and point kernels

// interval.cpp
extern const uint64_t interval_fingerprint;
void fill_interval(Module& m); // interval kernels

} // namespace shapes::bake::generated
