// Filling a bake::Module from the two headers shapesc generates for a model:
//   shapesc compile M.shape --target cpp          -> namespace shapes_gen::<m>
//   shapesc compile M.shape --target cpp-interval -> namespace shapes_gen::<m>::iv
// Include both, then SHAPES_BAKE_DEFINE_MODULE(fn, shapes_gen::<m>) defines
//   shapes::bake::Module fn(uint64_t code_hash);
// in the current namespace. The translation unit must be built with
// SHAPES_INTERVAL_FLAGS (-frounding-math -ffp-contract=off).
//
// The module can also be filled from several translation units compiled in
// parallel (the bake program does this): one of them fills the tables with
// SHAPES_BAKE_FILL_TABLES(m, NS), and each fills the kernels of the patches
// it was given with SHAPES_BAKE_FILL_KERNELS(m, NS, keep), `keep` a
// constexpr function of the patch index.
//
// The generated tables are read only in constant expressions, patch by
// patch, so a translation unit compiles only the kernels it stores: the
// point normals and second derivatives, which the bake never calls, and
// other units' patches are parsed but never compiled.
//
// A macro rather than a template: the generated code is a namespace of
// tables and static functions, not a type. The static functions stay local
// to the translation unit, so point and interval code, or the same model
// compiled with other flags elsewhere, never merge at link time.
#pragma once

#include <cstddef>
#include <iterator>
#include <type_traits>
#include <utility>

#include "shapes/bake.hpp"

namespace shapes::bake::fill_detail {

// f(std::integral_constant<std::size_t, K>{}) for every K.
template <class F, std::size_t... K> void each(F&& f, std::index_sequence<K...>) {
    (f(std::integral_constant<std::size_t, K>{}), ...);
}

constexpr bool every(std::size_t) {
    return true;
}

} // namespace shapes::bake::fill_detail

// Patches, solids, pairs and objects; sizes m.kernels.patch.
#define SHAPES_BAKE_FILL_TABLES(m, NS)                                                             \
    do {                                                                                           \
        ::shapes::bake::Module& m_ = (m);                                                          \
        m_.patches.resize(std::size_t(NS::patch_count));                                           \
        m_.kernels.patch.resize(std::size_t(NS::patch_count));                                     \
        ::shapes::bake::fill_detail::each(                                                         \
            [&](auto k_) {                                                                         \
                constexpr std::size_t K = decltype(k_)::value;                                     \
                ::shapes::bake::PatchDesc& d = m_.patches[K];                                      \
                d.name = NS::patches[K].name;                                                      \
                d.lo = {NS::patches[K].u_lo, NS::patches[K].v_lo};                                 \
                d.hi = {NS::patches[K].u_hi, NS::patches[K].v_hi};                                 \
                d.periodic = {NS::patches[K].u_periodic, NS::patches[K].v_periodic};               \
                d.flip = NS::patches[K].flip;                                                      \
            },                                                                                     \
            std::make_index_sequence<std::size_t(NS::patch_count)>{});                             \
        for (int s = 0; s < int(std::size(NS::solids)); ++s)                                       \
            for (int j = 0; j < NS::solids[s].count; ++j)                                          \
                m_.patches[std::size_t(NS::solid_patches[NS::solids[s].first + j])].solid = s;     \
        m_.pairs.reserve(std::size_t(NS::pair_count));                                             \
        m_.kernels.ab.reserve(std::size_t(NS::pair_count));                                        \
        for (int k = 0; k < NS::pair_count; ++k) {                                                 \
            m_.pairs.push_back(                                                                    \
                {NS::pairs[k].object, NS::pairs[k].csg, NS::pairs[k].a, NS::pairs[k].b});          \
            m_.kernels.ab.push_back({NS::pairs[k].a, NS::pairs[k].b});                             \
        }                                                                                          \
        for (int o = 0; o < NS::object_count; ++o) {                                               \
            m_.objects.push_back(NS::objects[o].name);                                             \
            m_.roots.push_back(NS::objects[o].root);                                               \
        }                                                                                          \
        for (const auto& c_ : NS::csg_nodes)                                                       \
            m_.csg.push_back({::shapes::bake::CsgOp(int(c_.op)), c_.solid, c_.left, c_.right});    \
    } while (false)

// The point and interval kernels of every patch K with keep(K); the tables
// must have been filled (m.kernels.patch sized).
#define SHAPES_BAKE_FILL_KERNELS(m, NS, keep)                                                      \
    do {                                                                                           \
        ::shapes::bake::Module& m_ = (m);                                                          \
        ::shapes::bake::fill_detail::each(                                                         \
            [&](auto k_) {                                                                         \
                constexpr std::size_t K = decltype(k_)::value;                                     \
                if constexpr (keep(K)) {                                                           \
                    ::shapes::bake::PatchKernels& p = m_.kernels.patch[K];                         \
                    constexpr auto eval = NS::patches[K].eval;                                     \
                    constexpr auto d1 = NS::patches[K].d1;                                         \
                    constexpr auto eval_iv = NS::iv::patches[K].eval;                              \
                    constexpr auto ed1_iv = NS::iv::patches[K].ed1;                                \
                    constexpr auto d2_iv = NS::iv::patches[K].d2;                                  \
                    p.eval = eval;                                                                 \
                    p.d1 = d1;                                                                     \
                    p.eval_iv = eval_iv;                                                           \
                    p.ed1_iv = ed1_iv;                                                             \
                    p.d2_iv = d2_iv;                                                               \
                }                                                                                  \
            },                                                                                     \
            std::make_index_sequence<std::size_t(NS::patch_count)>{});                             \
    } while (false)

// The whole module in one translation unit.
#define SHAPES_BAKE_DEFINE_MODULE(fn, NS)                                                          \
    inline ::shapes::bake::Module fn(uint64_t code_hash) {                                         \
        ::shapes::bake::Module m;                                                                  \
        m.code_hash = code_hash;                                                                   \
        SHAPES_BAKE_FILL_TABLES(m, NS);                                                            \
        SHAPES_BAKE_FILL_KERNELS(m, NS, ::shapes::bake::fill_detail::every);                       \
        return m;                                                                                  \
    }
