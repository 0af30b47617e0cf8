// Filling a bake::Module from the two headers shapesc generates for a model:
//   shapesc compile M.shape --target cpp          -> namespace shapes_gen::<m>
//   shapesc compile M.shape --target cpp-interval -> namespace shapes_gen::<m>::iv
// Include both, then SHAPES_BAKE_DEFINE_MODULE(fn, shapes_gen::<m>) defines
//   shapes::bake::Module fn(uint64_t code_hash);
// in the current namespace. The translation unit must be built with
// SHAPES_INTERVAL_FLAGS (-frounding-math -ffp-contract=off).
//
// The two halves can also live in two translation units, compiled in
// parallel (the bake program does this): with only the point header,
// SHAPES_BAKE_DEFINE_POINT(fn, NS) defines void fn(Module&), which fills the
// tables (patches, solids, pairs, objects) and the point kernels; with only
// the interval header, SHAPES_BAKE_DEFINE_INTERVAL(fn, NS) defines
// void fn(Module&), which fills the interval kernels.
//
// A macro rather than a template: the generated code is a namespace of
// tables and static functions, not a type. The static functions stay local
// to the translation unit, so point and interval code, or the same model
// compiled with other flags elsewhere, never merge at link time.
#pragma once

#include <iterator>

#include "shapes/bake.hpp"

#define SHAPES_BAKE_DEFINE_POINT(fn, NS)                                                           \
    void fn(::shapes::bake::Module& m) {                                                           \
        namespace P_ = NS;                                                                         \
        for (int i = 0; i < P_::patch_count; ++i) {                                                \
            const auto& p = P_::patches[i];                                                        \
            ::shapes::bake::PatchDesc d;                                                           \
            d.name = p.name;                                                                       \
            d.lo = {p.u_lo, p.v_lo};                                                               \
            d.hi = {p.u_hi, p.v_hi};                                                               \
            d.periodic = {p.u_periodic, p.v_periodic};                                             \
            m.patches.push_back(d);                                                                \
        }                                                                                          \
        for (int s = 0; s < int(std::size(P_::solids)); ++s)                                       \
            for (int j = 0; j < P_::solids[s].count; ++j)                                          \
                m.patches[P_::solid_patches[P_::solids[s].first + j]].solid = s;                   \
        for (int k = 0; k < P_::pair_count; ++k)                                                   \
            m.pairs.push_back(                                                                     \
                {P_::pairs[k].object, P_::pairs[k].csg, P_::pairs[k].a, P_::pairs[k].b});          \
        for (int o = 0; o < P_::object_count; ++o) m.objects.push_back(P_::objects[o].name);       \
        auto& K = m.kernels;                                                                       \
        K.pair_FJ = [](int k, const double* u, double* F, double(*J)[4]) {                         \
            P_::pair_FJ(k, u, F, J);                                                               \
        };                                                                                         \
        K.patch_eval = [](int i, double u, double v, double* P) { P_::patches[i].eval(u, v, P); }; \
    }

#define SHAPES_BAKE_DEFINE_INTERVAL(fn, NS)                                                        \
    void fn(::shapes::bake::Module& m) {                                                           \
        namespace I_ = NS::iv;                                                                     \
        auto& K = m.kernels;                                                                       \
        K.patch_eval_iv = [](int i, const ::shapes::Interval& u, const ::shapes::Interval& v,      \
                             ::shapes::Interval* P) { I_::patches[i].eval(u, v, P); };             \
        K.pair_F_iv = [](int k, const ::shapes::Interval* u, ::shapes::Interval* F) {              \
            I_::pair_F(k, u, F);                                                                   \
        };                                                                                         \
        K.pair_FJ_iv = [](int k, const ::shapes::Interval* u, ::shapes::Interval* F,               \
                          ::shapes::Interval(*J)[4]) { I_::pair_FJ(k, u, F, J); };                 \
        K.pair_D2_iv = [](int k, const ::shapes::Interval* u, ::shapes::Interval(*H)[4][4]) {      \
            I_::pair_D2(k, u, H);                                                                  \
        };                                                                                         \
    }

// Both halves in one translation unit.
#define SHAPES_BAKE_DEFINE_MODULE(fn, NS)                                                          \
    namespace fn##_detail {                                                                        \
        inline SHAPES_BAKE_DEFINE_POINT(point, NS) inline SHAPES_BAKE_DEFINE_INTERVAL(interval,    \
                                                                                      NS)          \
    }                                                                                              \
    inline ::shapes::bake::Module fn(uint64_t code_hash) {                                         \
        ::shapes::bake::Module m;                                                                  \
        m.code_hash = code_hash;                                                                   \
        fn##_detail::point(m);                                                                     \
        fn##_detail::interval(m);                                                                  \
        return m;                                                                                  \
    }
