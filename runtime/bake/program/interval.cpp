// The bake program's interval half: the model's interval kernels. A fixed
// source that `shapesc bake` compiles per model with
//   SHAPES_BAKE_INTERVAL_HEADER="path"   shapesc compile --target cpp-interval
//   SHAPES_BAKE_NS=shapes_gen::<module>  the generated namespace
// and the interval flags (-frounding-math -ffp-contract=off -fno-fast-math),
// without which the kernels' enclosures are not sound.
#ifndef SHAPES_BAKE_INTERVAL_HEADER
#error "compile with -DSHAPES_BAKE_INTERVAL_HEADER=\"path\" (shapesc bake does)"
#endif
#ifndef SHAPES_BAKE_NS
#error "compile with -DSHAPES_BAKE_NS=shapes_gen::<module> (shapesc bake does)"
#endif

#include SHAPES_BAKE_INTERVAL_HEADER

#include "../abi.hpp"
#include "generated.hpp"
#include "shapes/bake_module.hpp"

namespace shapes::bake::generated {

const uint64_t interval_fingerprint = abi::fingerprint();

SHAPES_BAKE_DEFINE_INTERVAL(fill_interval, SHAPES_BAKE_NS)

} // namespace shapes::bake::generated
