// What the model's translation units (unit.cpp, compiled by `shapesc bake`
// against the generated headers, several at once) give the bake program's
// main (main.cpp, built once with the project).
#pragma once

#include <cstdint>
#include <vector>

#include "shapes/bake.hpp"

namespace shapes::bake::generated {

struct Unit {
    int index = 0, count = 0;          // this unit, of how many
    const char* module_name = nullptr; // the generated namespace's last component
    uint64_t code_hash = 0;            // shobj::code_hash of the point header's text
    // abi::fingerprint() as the unit saw shapes/bake.hpp and shapes/curve.hpp
    // when it was compiled: main compares it with the library's, so that a
    // library older than the headers is refused.
    uint64_t fingerprint = 0;
    void (*fill_tables)(Module&) = nullptr;  // unit 0 only: patches, pairs, objects
    void (*fill_kernels)(Module&) = nullptr; // the kernels of this unit's patches
};

// Each unit adds itself from a static initializer, before main runs.
bool add_unit(const Unit& unit);
const std::vector<Unit>& units();

} // namespace shapes::bake::generated
