#pragma once
// LAMMPS data files of atom_style sphere: Atoms lines `id type diameter density x y z`,
// optionally followed by three image flags, so that `read_data` starts LAMMPS from a
// loosepack state and a state comes back from `write_data`.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "loosepack/core/packing.hpp"
#include "loosepack/io/imported_scene.hpp"

namespace loosepack {

// One atom type per distinct diameter, smallest first; density 6 / (pi d^3), so that the
// mass is 1 (LAMMPS's sphere style takes the mass as density x 4 pi r^3 / 3 in 2D as well);
// box [0, L) per axis, in 2D z = 0 and a z range of [-0.5, 0.5] (LAMMPS's `dimension 2`).
// A sheared box adds LAMMPS's triclinic line `xy 0 0 xy xz yz`, xy = shear L, and positions
// are wrapped into the tilted cell. The first line says `loosepack state, dimension D` (and
// `, shear S` when sheared). Numbers have 17 significant digits.
template <int D>
std::string to_lammps_data(const Packing<D>& p);

template <int D>
void write_lammps_data(const std::filesystem::path& path, const Packing<D>& p);

// Reads a data file of atom_style sphere: header keywords in any order, comments and extra
// sections (Masses, Velocities, ...) ignored, image flags ignored, the box origin shifted
// to 0. The box must be square (2D) or cubic (3D) to 1e-12 relative and tilted (an `xy xz yz`
// line) by xy only, |xy| <= L / 2: the scene's shear is shear_of_tilt(xy, L), or the
// loosepack title's shear, which must agree with xy to 1e-12 L. Ids 1..N once each, in any
// order (the scene is in id order); diameters and densities finite and > 0. The dimension:
// `dim` when given (it must agree with a loosepack header), else the loosepack header's,
// else 2 when every z is 0 and the z extent differs from the x extent, else 3.
// Every failure throws InputError naming source, the line and the bad value.
ImportedScene parse_lammps_data(std::string_view text, const std::string& source,
                                std::optional<int> dim = std::nullopt);

// parse_lammps_data of a file, with its name as source.
ImportedScene read_lammps_data(const std::filesystem::path& path, std::optional<int> dim = std::nullopt);

}  // namespace loosepack
