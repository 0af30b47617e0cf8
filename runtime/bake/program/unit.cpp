// One of the bake program's model units: the tables (unit 0) and the point
// and interval kernels of the patches this unit was given. A fixed source
// that `shapesc bake` compiles several times per model, at the same time,
// with
//   SHAPES_BAKE_POINT_HEADER="path"      shapesc compile --target cpp
//   SHAPES_BAKE_INTERVAL_HEADER="path"   shapesc compile --target cpp-interval
//   SHAPES_BAKE_UNITS_HEADER="path"      shapes_bake_unit_of[]: each patch's unit
//   SHAPES_BAKE_UNIT=i, SHAPES_BAKE_UNITS=n
//   SHAPES_BAKE_NS=shapes_gen::<module>  the generated namespace
//   SHAPES_BAKE_MODULE_NAME="<module>"   its last component
//   SHAPES_BAKE_CODE_HASH=0x...ull       shobj::code_hash of the point header's text
// and the interval flags (-frounding-math -ffp-contract=off -fno-fast-math),
// without which the interval kernels' enclosures are not sound.
#if !defined(SHAPES_BAKE_POINT_HEADER) || !defined(SHAPES_BAKE_INTERVAL_HEADER) ||                 \
    !defined(SHAPES_BAKE_UNITS_HEADER)
#error "compile with -DSHAPES_BAKE_POINT_HEADER=..., _INTERVAL_HEADER=... and _UNITS_HEADER=..."
#endif
#if !defined(SHAPES_BAKE_UNIT) || !defined(SHAPES_BAKE_UNITS) || !defined(SHAPES_BAKE_NS) ||       \
    !defined(SHAPES_BAKE_MODULE_NAME) || !defined(SHAPES_BAKE_CODE_HASH)
#error                                                                                             \
    "compile with -DSHAPES_BAKE_UNIT=i -DSHAPES_BAKE_UNITS=n -DSHAPES_BAKE_NS=... -DSHAPES_BAKE_MODULE_NAME=\"...\" -DSHAPES_BAKE_CODE_HASH=0x...ull (shapesc bake does)"
#endif

#include SHAPES_BAKE_POINT_HEADER
#include SHAPES_BAKE_INTERVAL_HEADER
#include SHAPES_BAKE_UNITS_HEADER

#include <iterator>

#include "../abi.hpp"
#include "generated.hpp"
#include "shapes/bake_module.hpp"

namespace {

static_assert(std::size(shapes_bake_unit_of) == std::size_t(SHAPES_BAKE_NS::patch_count),
              "the units header does not belong to this model");

constexpr bool keep(std::size_t patch) {
    return shapes_bake_unit_of[patch] == SHAPES_BAKE_UNIT;
}

#if SHAPES_BAKE_UNIT == 0
void fill_tables(shapes::bake::Module& m) {
    SHAPES_BAKE_FILL_TABLES(m, SHAPES_BAKE_NS);
}
#endif

void fill_kernels(shapes::bake::Module& m) {
    SHAPES_BAKE_FILL_KERNELS(m, SHAPES_BAKE_NS, keep);
}

shapes::bake::generated::Unit unit() {
    shapes::bake::generated::Unit u;
    u.index = SHAPES_BAKE_UNIT;
    u.count = SHAPES_BAKE_UNITS;
    u.module_name = SHAPES_BAKE_MODULE_NAME;
    u.code_hash = SHAPES_BAKE_CODE_HASH;
    u.fingerprint = shapes::bake::abi::fingerprint();
#if SHAPES_BAKE_UNIT == 0
    u.fill_tables = fill_tables;
#endif
    u.fill_kernels = fill_kernels;
    return u;
}

[[maybe_unused]] const bool added = shapes::bake::generated::add_unit(unit());

} // namespace
