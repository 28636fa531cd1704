#include "loosepack/core/memory_limit.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"

namespace loosepack {

namespace {

// Headroom over the sums below, which count the live data structures but not the
// allocator's slack or vectors caught mid-growth.
constexpr double safety = 1.5;

// Neighbour-list pairs per particle at phi < 1 (3D monodisperse, reach 1.4 d: 11; 2D
// bidisperse, reach 1.8: 4.4).
double pairs_per_particle(int dim) { return dim == 3 ? 12.0 : 5.0; }

}  // namespace

// Half the kissing number (3D: 12; 2D: a disc of 1.4 among discs of 1 touches at most 7).
double max_contacts_per_particle(int dim) { return dim == 3 ? 6.0 : 4.0; }

double protocol_bytes(int dim, double n, double contacts, bool frictional) {
  const double dofs = dim + (frictional ? (dim == 3 ? 3 : 1) : 0);
  // Per coordinate: 2 x 10 L-BFGS vectors, NLopt's workspace and the system's own copies.
  const double per_dof = 42 * 8.0;
  // Positions and radii in the system, lists and cells (32-byte records, several copies),
  // packings held by the protocol (jammed, trial, best), index arrays, and a state's JSON
  // tree and text (about 220 bytes a particle, twice while a checkpoint is formatted).
  const double per_particle = dofs * per_dof + 600.0 + 500.0;
  // Every Verlet pair in four forms (pairs, ordered, candidates, build scratch), doubled for
  // growth.
  const double per_pair = 200.0;
  // A contact: its record in the force loop and measures, its spring (friction), and its
  // JSON object in a state (six keys in a std::map, two arrays, the text).
  const double per_contact = 150.0 + (frictional ? 200.0 : 0.0) + 1200.0;
  return safety * (n * per_particle + n * pairs_per_particle(dim) * per_pair + contacts * per_contact);
}

double rigidity_bytes(int dim, double n, bool frictional) {
  // Fitted over measured peaks of `loosepack analyse` (OPENBLAS_NUM_THREADS=1) on jammed
  // and tiled jammed states, above the executable's baseline: 3D, c n^(4/3) with c about
  // 2100 bytes (N = 1024 to 16384); 2D, c n log2 n with c about 260 bytes (N = 16384,
  // 65536). Friction doubles the coordinates (rotations) and a sticking contact gives D
  // constraints: 3D N = 8192 took 3.2 times the frictionless peak (0.88 GB).
  const double m = std::max(n, 2.0);
  const double base = dim == 3 ? 3200.0 * std::pow(m, 4.0 / 3.0) : 400.0 * m * std::log2(m);
  return base * (frictional ? 3.0 : 1.0);
}

double decompression_bytes(int dim, double n, bool frictional) {
  return baseline_bytes + protocol_bytes(dim, n, n * max_contacts_per_particle(dim), frictional);
}

double json_parse_bytes(double file_bytes) { return 10.0 * file_bytes; }

namespace {

std::optional<double> available(const char** source) {
  std::ifstream meminfo("/proc/meminfo");
  std::string line;
  while (std::getline(meminfo, line)) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream fields(line.substr(13));
    double kb = 0.0;
    if (fields >> kb && kb > 0.0) {
      *source = "MemAvailable in /proc/meminfo";
      return kb * 1024.0;
    }
  }
  const long pages = ::sysconf(_SC_AVPHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) {
    *source = "sysconf(_SC_AVPHYS_PAGES)";
    return static_cast<double>(pages) * static_cast<double>(page);
  }
  return std::nullopt;
}

}  // namespace

std::optional<double> available_memory_bytes() {
  const char* source = nullptr;
  return available(&source);
}

std::string format_bytes(double bytes) {
  if (bytes >= 1e12) return fmt::format("{:.3g} TB", bytes / 1e12);
  if (bytes >= 1e9) return fmt::format("{:.3g} GB", bytes / 1e9);
  if (bytes >= 1e6) return fmt::format("{:.3g} MB", bytes / 1e6);
  return fmt::format("{:.3g} kB", bytes / 1e3);
}

void require_memory(double need_bytes, const std::string& what, const std::string& how) {
  const char* source = nullptr;
  const auto free = available(&source);
  if (!free || need_bytes <= *free) return;
  throw InputError(fmt::format(
      "{} needs about {} of memory (estimate: {}), but only {} is available ({}); refused "
      "before allocating",
      what, format_bytes(need_bytes), how, format_bytes(*free), source));
}

}  // namespace loosepack
