// The bake program's point half: the model's tables and point kernels. A fixed
// source that `shapesc bake` compiles per model with
//   SHAPES_BAKE_POINT_HEADER="path"      shapesc compile --target cpp
//   SHAPES_BAKE_NS=shapes_gen::<module>  the generated namespace
//   SHAPES_BAKE_MODULE_NAME="<module>"   its last component
//   SHAPES_BAKE_CODE_HASH=0x...ull       shobj::code_hash of the point header's text
// and the interval flags (-frounding-math -ffp-contract=off -fno-fast-math),
// as every part of the program. It runs at the same time as interval.cpp's
// compile.
#ifndef SHAPES_BAKE_POINT_HEADER
#error "compile with -DSHAPES_BAKE_POINT_HEADER=\"path\" (shapesc bake does)"
#endif
#if !defined(SHAPES_BAKE_NS) || !defined(SHAPES_BAKE_MODULE_NAME) || !defined(SHAPES_BAKE_CODE_HASH)
#error                                                                                             \
    "compile with -DSHAPES_BAKE_NS=..., -DSHAPES_BAKE_MODULE_NAME=\"...\" and -DSHAPES_BAKE_CODE_HASH=0x...ull"
#endif

#include SHAPES_BAKE_POINT_HEADER

#include "../abi.hpp"
#include "generated.hpp"
#include "shapes/bake_module.hpp"

namespace shapes::bake::generated {

const char* const module_name = SHAPES_BAKE_MODULE_NAME;
const uint64_t code_hash = SHAPES_BAKE_CODE_HASH;
const uint64_t point_fingerprint = abi::fingerprint();

SHAPES_BAKE_DEFINE_POINT(fill_point, SHAPES_BAKE_NS)

} // namespace shapes::bake::generated
