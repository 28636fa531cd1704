#pragma once
// Extended-XYZ export so that OVITO and ASE can open any state: a Lattice, pbc flags and per
// particle a species (one per distinct diameter), the position and the radius.
#include <filesystem>
#include <string>

#include "loosepack/core/packing.hpp"

namespace loosepack {

// Species names, smallest diameter first: single-letter element symbols (B, C, F, H, ...),
// then two-letter ones, then X. ASE refuses names that are not element symbols.
std::string xyz_species_name(int index);

// 2D states get z = 0, a z cell of the largest diameter and pbc="T T F".
template <int D>
std::string to_extended_xyz(const Packing<D>& p);

template <int D>
void write_xyz(const std::filesystem::path& path, const Packing<D>& p);

}  // namespace loosepack
