#pragma once
// LAMMPS text dumps (the `dump custom` layout) of loosepack states, one frame per state, so
// that OVITO and LAMMPS's tools read a decompression as a trajectory. Written only.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "loosepack/core/packing.hpp"

namespace loosepack {

// One frame: ITEM: TIMESTEP, NUMBER OF ATOMS, BOX BOUNDS pp pp pp ([0, L) per axis; in 2D z
// in [-0.5, 0.5]; a sheared box: BOX BOUNDS xy xz yz pp pp pp, LAMMPS's bounding box of the
// tilted cell and the tilts xy = shear L, 0, 0) and ATOMS id type x y z radius fx fy fz, ids
// 1..N in packing order, types one per distinct diameter (smallest first, as in the LAMMPS
// data file), positions wrapped, z = fz = 0 in 2D. The force is the sum of the contact forces on the particle at its
// position (with the packing's committed springs): the residual of a balanced state.
template <int D>
std::string lammps_dump_frame(const Packing<D>& p, long step);

// Appends lammps_dump_frame(p, step) to path (created if missing) and syncs it to disk. A
// kill mid-append leaves a partial last frame, which scan_lammps_dump does not count.
template <int D>
void append_lammps_dump_frame(const std::filesystem::path& path, const Packing<D>& p, long step);

// The complete frames at the start of a dump of `atoms` atoms in the layout above.
struct DumpScan {
  std::vector<long> steps;           // their timesteps, in file order
  std::vector<std::uintmax_t> ends;  // byte offset just past each
  std::uintmax_t file_bytes = 0;
};

// Reads frames until the first that is incomplete or not of this layout; a missing file has
// none. Throws InputError when the file cannot be read.
DumpScan scan_lammps_dump(const std::filesystem::path& path, int atoms);

// Cuts the dump back to its first `frames` complete frames (of a scan of it).
void keep_lammps_dump_frames(const std::filesystem::path& path, const DumpScan& scan, std::size_t frames);

}  // namespace loosepack
