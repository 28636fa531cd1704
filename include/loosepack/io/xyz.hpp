#pragma once
// Extended XYZ, so that OVITO and ASE open any state and a state comes back from them: a
// Lattice, pbc flags and per particle a species (one per distinct diameter), the position
// and the radius.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "loosepack/core/packing.hpp"
#include "loosepack/io/imported_scene.hpp"

namespace loosepack {

// Species names, smallest diameter first: single-letter element symbols (B, C, F, H, ...),
// then two-letter ones, then X. ASE refuses names that are not element symbols.
std::string xyz_species_name(int index);

// 2D states get z = 0, a z cell of the largest diameter and pbc="T T F". A sheared box has
// the lattice vectors (L, 0, 0), (shear L, L, 0), (0, 0, Lz) and a key shear=S.
template <int D>
std::string to_extended_xyz(const Packing<D>& p);

template <int D>
void write_xyz(const std::filesystem::path& path, const Packing<D>& p);

// Reads one frame as ASE, OVITO and write_xyz write it: line 1 the atom count, line 2
// key=value pairs (keys in any case, values bare, "quoted" or {braced}) with a Lattice,
// square or cubic to 1e-12 relative and diagonal but for the x component xy of the second
// vector, |xy| <= L / 2: the scene's shear is shear_of_tilt(xy, L), or the key shear=S when
// given (it must agree with xy to 1e-12 L); optional pbc and Origin, and Properties (by
// default species:S:1:pos:R:3) with pos:R:3 and a radius:R:1, radii:R:1 or diameter:R:1
// column; other columns are skipped by their declared widths and checked against their types
// (S, R, I, L). The dimension: `dim` when given, else 2 when pbc says "T T F" or every z is
// 0 and the Lattice's z entry differs from L, else 3. Positions are taken from the Origin
// (0 without one). Every failure throws InputError naming source, the line and the bad value.
ImportedScene parse_extended_xyz(std::string_view text, const std::string& source,
                                 std::optional<int> dim = std::nullopt);

// parse_extended_xyz of a file, with its name as source.
ImportedScene read_extended_xyz(const std::filesystem::path& path, std::optional<int> dim = std::nullopt);

}  // namespace loosepack
