#pragma once
// The load of a body face on its outer particle layer ([[solid.load]] type = "edge" with
// at_face = true, docs/solid.md): the traction acts on the face itself, dx/2 beyond the outer
// particles, not on the particles. Moving each force f_k from its face point to its particle
// drops the moment r e_a x f_k (e_a the face normal, r = +-dx/2 along it); normal forces
// linear in the tangential coordinates t of the particles (about their mean) give it back:
//   f_n,k = alpha . (t_k - t_mean),  zero net force, moment sum_k r e_a x f_k.
// Without them the lever arm of an end load is short by dx/2 (an O(dx) stiffening).

#include "fsi/core/types.hpp"

#include <span>

namespace fsi::solid {

using core::Index;
using core::Vec;

// Adds those normal forces to forces[k], the force on particle selected[k] (reference
// positions X). axis: the face normal's axis (0 x, 1 y, 2 z); r: the signed distance from the
// particles to the face along it (+dx/2 for a face "+axis"). Returns false, forces unchanged,
// when the particles do not span the face (a single particle; in 3D also a single row).
bool add_face_couple(std::span<const Vec> X, std::span<const Index> selected, int axis, double r,
                     std::span<Vec> forces);

} // namespace fsi::solid
