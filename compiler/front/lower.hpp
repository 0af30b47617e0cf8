// Lowering: the value of one `object` declaration into the ir::Scene.
//
// Only what an object reaches is emitted. Within one object, a patch, solid
// or CSG node that is shared (the same value reached twice) is emitted once,
// so the object's CSG is a DAG whose children always precede their parents;
// the same value reached from two objects is emitted once per object. Patch
// names are `<object>_<k>`, k counting the object's patches in order of first
// appearance: unique C identifiers, since object names are identifiers.
#pragma once

#include "value.hpp"

#include <string>

namespace shapes::front {

// `value` must be a solid or a csg. Returns the index of the new ir::Object.
int lower_object(const std::string& name, const Value& value, const ir::SourceLoc& loc,
                 ir::Scene& scene);

} // namespace shapes::front
