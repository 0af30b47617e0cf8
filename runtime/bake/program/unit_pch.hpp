// The headers every model unit of the bake program includes (unit.cpp, the
// generated headers), precompiled once per build tree with the units' flags
// (compiler/driver/CMakeLists.txt) and given to each unit with -include.
// Only what does not depend on the model: the generated code is not here.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <type_traits>
#include <utility>

#include "shapes/bake.hpp"
#include "shapes/bake_module.hpp"
#include "shapes/interval.hpp"
#include "shapes/poly.hpp"
