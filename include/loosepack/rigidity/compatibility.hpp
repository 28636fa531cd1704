#pragma once
// The rigidity (compatibility) matrix C of a contact network: one row per constraint,
// mapping the coordinates of a DofMap onto the relative contact displacements that the
// contact resists. A frictionless or sliding contact resists only the normal one,
// n . (dx_i - dx_j); a sticking frictional contact resists the whole du (DESIGN.md
// section 2), written as that normal row and D - 1 rows t_a . du, t_a an orthonormal
// basis of its tangent plane. Floppy modes are the null vectors of C; self-stresses those
// of C^T.
#include "loosepack/rigidity/dof_map.hpp"
#include "loosepack/rigidity/network.hpp"
#include "loosepack/rigidity/sparse.hpp"

namespace loosepack::rigidity {

// Constraints a contact imposes: 1 (frictionless or sliding) or D (sticking).
template <int D>
int constraints_of(const ContactNetwork<D>& network, const NetworkContact<D>& c) {
  return network.frictional && !c.sliding ? D : 1;
}

// Contacts with an excluded particle are left out; pinned coordinates have no column.
template <int D>
SparseMatrix compatibility_matrix(const ContactNetwork<D>& network, const DofMap<D>& dofs);

// Floppy modes of single particles, summed: for each particle of the map, the null space of
// its own columns of c, i.e. its motions with every other particle held fixed. Each is a
// floppy mode of c by itself, and those of different particles are independent. With
// friction in 3D, a sphere with two sticking contacts has one: it rolls along the groove
// between them. Use an unpinned map, so that every particle has all its coordinates.
template <int D>
std::int64_t local_floppy_modes(const SparseMatrix& c, const DofMap<D>& dofs, int particles);

}  // namespace loosepack::rigidity
