// Compile-time values of the evaluator.
//
// A float is one graph node: a known number is a Const node (the graph's
// constructors fold constants), a symbolic one a node over Var 0 and Var 1.
// vec2/vec3 are 2 or 3 such nodes; the graph itself is scalar. Every other
// value is immutable and shared: lists, profiles (cubic Bezier segments with
// known control points), patches, solids, CSG trees and functions. Sharing is
// safe because nothing is ever mutated after construction, and it cannot form
// cycles (a lambda captures the values of its free variables, never a frame),
// so shared_ptr frees everything.
//
// Type::Error is the poison value: the result of an expression whose error has
// been reported. Every operation on poison quietly gives poison, so one
// mistake is reported once.
#pragma once

#include "../ir/scene.hpp"
#include "ast.hpp"

#include <array>
#include <memory>
#include <vector>

namespace shapes::front {

enum class Type : uint8_t { Error, Float, Bool, Vec2, Vec3, List, Profile, Patch, Solid, Csg, Fn };
const char* type_text(Type t);

struct Value;
using ListVal = std::vector<Value>;

// One cubic Bezier segment: x[k], y[k] are the k-th control point.
struct Bezier {
    std::array<double, 4> x, y;
};
struct ProfileVal {
    std::vector<Bezier> segments;
};

struct PatchVal {
    ir::ParamDomain u, v;
    std::array<ir::NodeId, 3> position{ir::kNoNode, ir::kNoNode, ir::kNoNode};
    std::vector<ir::Attribute> attributes;
    bool flip = false;
    ir::SourceLoc loc;
};
using PatchPtr = std::shared_ptr<const PatchVal>;

struct SolidVal {
    std::vector<PatchPtr> patches;
    ir::SourceLoc loc;
};
using SolidPtr = std::shared_ptr<const SolidVal>;

struct CsgVal {
    ir::CsgOp op = ir::CsgOp::Leaf;
    SolidPtr solid; // Leaf
    std::shared_ptr<const CsgVal> left, right;
    ir::SourceLoc loc;
};
using CsgPtr = std::shared_ptr<const CsgVal>;

// A function value: a top-level fn, a lambda with its captured values, or a
// builtin.
struct FnVal {
    const Decl* decl = nullptr;
    const Expr* lambda = nullptr;
    int builtin = -1;
    std::vector<Value> captures; // lambda: values for lambda->captures, in order
};

struct Value {
    Type type = Type::Error;
    bool boolean = false;
    std::array<ir::NodeId, 3> num{ir::kNoNode, ir::kNoNode, ir::kNoNode};
    std::shared_ptr<const void> obj; // the ListVal, ProfileVal, ... named by `type`

    static Value error() { return Value{}; }
    static Value scalar(ir::NodeId n) {
        Value v;
        v.type = Type::Float;
        v.num[0] = n;
        return v;
    }
    static Value vec(int width, std::array<ir::NodeId, 3> comps) {
        Value v;
        v.type = width == 2 ? Type::Vec2 : Type::Vec3;
        v.num = comps;
        if (width == 2) v.num[2] = ir::kNoNode;
        return v;
    }
    static Value of_bool(bool b) {
        Value v;
        v.type = Type::Bool;
        v.boolean = b;
        return v;
    }
    template <class T> static Value object(Type t, std::shared_ptr<const T> p) {
        Value v;
        v.type = t;
        v.obj = std::move(p);
        return v;
    }

    bool is_error() const { return type == Type::Error; }
    // 1 for a float, 2 or 3 for a vector, 0 otherwise.
    int width() const {
        return type == Type::Float ? 1 : type == Type::Vec2 ? 2 : type == Type::Vec3 ? 3 : 0;
    }
    const ListVal& list() const { return *static_cast<const ListVal*>(obj.get()); }
    const ProfileVal& profile() const { return *static_cast<const ProfileVal*>(obj.get()); }
    PatchPtr patch() const { return std::static_pointer_cast<const PatchVal>(obj); }
    SolidPtr solid() const { return std::static_pointer_cast<const SolidVal>(obj); }
    CsgPtr csg() const { return std::static_pointer_cast<const CsgVal>(obj); }
    const FnVal& fn() const { return *static_cast<const FnVal*>(obj.get()); }
};

} // namespace shapes::front
