#include "loosepack/io/lammps_dump.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/energy/system.hpp"
#include "diameter_kinds.hpp"
#include "text_fields.hpp"

namespace loosepack {

namespace {

// Sum of the contact forces on each particle, D per particle in packing order.
template <int D, class T>
Eigen::VectorXd dump_contact_forces(const Packing<D>& p) {
  System<D, T> system(p);
  const Eigen::VectorXd x = System<D, T>::coordinates_of(p);
  Eigen::VectorXd force;
  system.evaluate(x, force);
  return force.head(static_cast<Eigen::Index>(D) * p.size());
}

constexpr std::string_view dump_atoms_header = "ITEM: ATOMS id type x y z radius fx fy fz";

}  // namespace

template <int D>
std::string lammps_dump_frame(const Packing<D>& p, long step) {
  const int n = p.size();
  if (p.positions.size() != p.diameters.size())
    throw RunError(fmt::format("cannot write a LAMMPS dump: {} positions for {} diameters",
                               p.positions.size(), p.diameters.size()));
  const DiameterKinds kinds = diameter_kinds(p.diameters);
  const Eigen::VectorXd force =
      p.frictional() ? dump_contact_forces<D, SpringTangential>(p) : dump_contact_forces<D, NoTangential>(p);

  fmt::memory_buffer out;
  const auto to = std::back_inserter(out);
  fmt::format_to(to, "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\n", step, n);
  if (!p.box.sheared()) {
    fmt::format_to(to, "ITEM: BOX BOUNDS pp pp pp\n0 {0:.17g}\n0 {0:.17g}\n", p.box.side);
    if constexpr (D == 3)
      fmt::format_to(to, "0 {:.17g}\n", p.box.side);
    else
      fmt::format_to(to, "-0.5 0.5\n");
  } else {
    // LAMMPS's triclinic dump (Howto_triclinic): the x bounds enclose the tilted cell,
    // xlo_bound = xlo + min(0, xy), xhi_bound = xhi + max(0, xy), and each line ends with a
    // tilt factor (xy, xz = 0, yz = 0); LAMMPS writes the same three lines in 2D.
    const double side = p.box.side, xy = p.box.shear * side;
    fmt::format_to(to, "ITEM: BOX BOUNDS xy xz yz pp pp pp\n{:.17g} {:.17g} {:.17g}\n0 {:.17g} 0\n",
                   std::min(0.0, xy), side + std::max(0.0, xy), xy, side);
    if constexpr (D == 3)
      fmt::format_to(to, "0 {:.17g} 0\n", side);
    else
      fmt::format_to(to, "-0.5 0.5 0\n");
  }
  fmt::format_to(to, "{}\n", dump_atoms_header);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double d = p.diameters[k];
    const int type = kinds.of(d) + 1;
    const Vec<D> x = p.box.wrap(p.positions[k]);
    const auto f = [&](int a) { return a < D ? force[static_cast<Eigen::Index>(D) * i + a] : 0.0; };
    fmt::format_to(to, "{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, type, x[0],
                   x[1], D == 3 ? x[D - 1] : 0.0, 0.5 * d, f(0), f(1), f(2));
  }
  return fmt::to_string(out);
}

template <int D>
void append_lammps_dump_frame(const std::filesystem::path& path, const Packing<D>& p, long step) {
  const std::string frame = lammps_dump_frame(p, step);
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int e = errno;
    const std::string message = fmt::format("cannot append to '{}' ({})", path.string(), std::strerror(e));
    if (e == EACCES || e == EPERM || e == EROFS || e == ENOENT || e == ENOTDIR || e == EISDIR)
      throw InputError(message);
    throw RunError(message);
  }
  const char* data = frame.data();
  std::size_t left = frame.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      throw RunError(
          fmt::format("cannot append to '{}': write failed ({})", path.string(), std::strerror(e)));
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    throw RunError(fmt::format("cannot append to '{}': fsync failed ({})", path.string(), std::strerror(e)));
  }
  if (::close(fd) != 0)
    throw RunError(
        fmt::format("cannot append to '{}': close failed ({})", path.string(), std::strerror(errno)));
}

DumpScan scan_lammps_dump(const std::filesystem::path& path, int atoms) {
  DumpScan scan;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return scan;
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(fmt::format("{}: cannot open for reading ({})", path.string(), std::strerror(errno)));
  std::uintmax_t offset = 0;
  std::string line;
  // One line with its newline; false at the end of the file or on a last line without one.
  const auto next = [&]() -> bool {
    if (!std::getline(in, line) || in.eof()) return false;
    offset += line.size() + 1;
    return true;
  };
  const std::string count = std::to_string(atoms);
  while (true) {
    if (!next() || line != "ITEM: TIMESTEP" || !next()) break;
    const auto step = text::integer(line);
    if (!step || !next() || line != "ITEM: NUMBER OF ATOMS" || !next() || line != count || !next() ||
        !line.starts_with("ITEM: BOX BOUNDS"))
      break;
    bool whole = next() && next() && next() && next() && line == dump_atoms_header;
    for (int i = 0; whole && i < atoms; ++i) whole = next() && text::fields(line).size() == 9;
    if (!whole) break;
    scan.steps.push_back(static_cast<long>(*step));
    scan.ends.push_back(offset);
  }
  if (in.bad()) throw InputError(fmt::format("{}: read error", path.string()));
  scan.file_bytes = std::filesystem::file_size(path, ec);
  return scan;
}

void keep_lammps_dump_frames(const std::filesystem::path& path, const DumpScan& scan, std::size_t frames) {
  const std::uintmax_t bytes = frames == 0 ? 0 : scan.ends.at(frames - 1);
  if (bytes == scan.file_bytes) return;
  std::error_code ec;
  std::filesystem::resize_file(path, bytes, ec);
  if (ec)
    throw RunError(
        fmt::format("cannot cut '{}' back to its first {} frames: {}", path.string(), frames, ec.message()));
}

template std::string lammps_dump_frame<2>(const Packing<2>&, long);
template std::string lammps_dump_frame<3>(const Packing<3>&, long);
template void append_lammps_dump_frame<2>(const std::filesystem::path&, const Packing<2>&, long);
template void append_lammps_dump_frame<3>(const std::filesystem::path&, const Packing<3>&, long);

}  // namespace loosepack
