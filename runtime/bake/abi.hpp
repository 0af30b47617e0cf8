// The layout of the types the bake program and the shapes_bake library pass
// to each other (shapes/bake.hpp, shapes/curve.hpp), as a number. The bake
// program's model units (program/unit.cpp) are compiled against the source
// tree's headers at bake time, but link libraries built
// earlier: if a header changed in between (a field added to Options, say)
// and the library was not rebuilt, the two disagree about every offset after
// the change and the bake reads garbage limits -- silently. Each unit
// records fingerprint() as it sees the headers; program/main.cpp compares
// each with library_fingerprint(), the same function as the library was
// compiled (report.cpp), and refuses to run when they differ.
//
// What is counted: the size of every type and the offset of every member
// that crosses the boundary. A member added later changes its type's size or
// the offsets after it in all but contrived cases (a field that fits into
// trailing padding); add it here too.
#pragma once

#include <cstddef>
#include <cstdint>

#include "shapes/bake.hpp"

namespace shapes::bake::abi {

// offsetof on types with std::string members is "conditionally supported";
// GCC and Clang compute it as for any other class without virtual bases.
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Winvalid-offsetof"
#endif

constexpr uint64_t mix(uint64_t h, uint64_t v) {
    // FNV-1a over the value's 8 bytes.
    for (int i = 0; i < 8; ++i) h = (h ^ ((v >> (8 * i)) & 0xff)) * 0x100000001b3ull;
    return h;
}

#define SHAPES_ABI_SIZE(T) h = mix(h, sizeof(T))
#define SHAPES_ABI_AT(T, m) h = mix(h, offsetof(T, m))

constexpr uint64_t fingerprint() {
    uint64_t h = 0xcbf29ce484222325ull;
    SHAPES_ABI_SIZE(Interval);
    SHAPES_ABI_SIZE(curve::ConvergenceRegion);
    SHAPES_ABI_SIZE(curve::ParamRegion);
    SHAPES_ABI_SIZE(curve::Curve);
    SHAPES_ABI_AT(curve::Curve, prev);
    SHAPES_ABI_AT(curve::Curve, next);
    SHAPES_ABI_SIZE(curve::CurveSet);
    SHAPES_ABI_AT(curve::CurveSet, curves);
    SHAPES_ABI_AT(curve::CurveSet, regions);
    SHAPES_ABI_AT(curve::CurveSet, conv);
    SHAPES_ABI_SIZE(PatchDesc);
    SHAPES_ABI_AT(PatchDesc, solid);
    SHAPES_ABI_SIZE(PairDesc);
    SHAPES_ABI_SIZE(Kernels);
    SHAPES_ABI_AT(Kernels, ab);
    SHAPES_ABI_SIZE(PatchKernels);
    SHAPES_ABI_AT(PatchKernels, d1);
    SHAPES_ABI_SIZE(Module);
    SHAPES_ABI_AT(Module, code_hash);
    SHAPES_ABI_AT(Module, patches);
    SHAPES_ABI_AT(Module, pairs);
    SHAPES_ABI_AT(Module, objects);
    SHAPES_ABI_AT(Module, kernels);
    SHAPES_ABI_SIZE(Options);
    SHAPES_ABI_AT(Options, max_depth);
    SHAPES_ABI_AT(Options, max_boxes);
    SHAPES_ABI_AT(Options, max_conv_regions);
    SHAPES_ABI_AT(Options, pair_time_limit_s);
    SHAPES_ABI_AT(Options, object);
    SHAPES_ABI_AT(Options, progress);
    SHAPES_ABI_SIZE(Diagnostic);
    SHAPES_ABI_AT(Diagnostic, box);
    SHAPES_ABI_AT(Diagnostic, condition);
    SHAPES_ABI_AT(Diagnostic, advice);
    SHAPES_ABI_SIZE(Stats);
    SHAPES_ABI_AT(Stats, t_cull_s);
    SHAPES_ABI_AT(Stats, newton_iterations_mean);
    SHAPES_ABI_AT(Stats, newton_failures);
    SHAPES_ABI_SIZE(ObjectResult);
    SHAPES_ABI_AT(ObjectResult, name);
    SHAPES_ABI_AT(ObjectResult, curves);
    SHAPES_ABI_AT(ObjectResult, stats);
    SHAPES_ABI_AT(ObjectResult, unresolved);
    SHAPES_ABI_SIZE(Result);
    return h;
}

#undef SHAPES_ABI_SIZE
#undef SHAPES_ABI_AT

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

// fingerprint() as the shapes_bake library was compiled (report.cpp).
uint64_t library_fingerprint();

} // namespace shapes::bake::abi
