#include "loosepack/io/lammps_data.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <numbers>
#include <optional>
#include <string_view>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "text_fields.hpp"
#include "diameter_kinds.hpp"

namespace loosepack {

namespace {

// Boxes whose extents agree to this (relative) are taken as square or cubic.
constexpr double data_extent_tolerance = 1e-12;

bool same_data_extent(double a, double b) {
  return std::abs(a - b) <= data_extent_tolerance * std::max(a, b);
}

void require_finite_for_data(double x, const std::string& name) {
  if (!std::isfinite(x))
    throw RunError(fmt::format("cannot write LAMMPS data: {} is {}, not a finite number", name, x));
}

}  // namespace

template <int D>
std::string to_lammps_data(const Packing<D>& p) {
  const int n = p.size();
  if (p.positions.size() != p.diameters.size())
    throw RunError(fmt::format("cannot write LAMMPS data: {} positions for {} diameters", p.positions.size(),
                               p.diameters.size()));
  if (!(p.box.side > 0.0) || !std::isfinite(p.box.side))
    throw RunError(fmt::format("cannot write LAMMPS data: box side is {}", p.box.side));
  const DiameterKinds kinds = diameter_kinds(p.diameters);
  const double side = p.box.side;

  if (!(std::abs(p.box.shear) <= 0.5))
    throw RunError(fmt::format("cannot write LAMMPS data: box shear is {}, outside [-0.5, 0.5]", p.box.shear));

  fmt::memory_buffer out;
  // A sheared box states its shear in the title as well: the tilt xy = shear L alone does not
  // always give the shear back to the bit.
  fmt::format_to(std::back_inserter(out), "loosepack state, dimension {}", D);
  if (p.box.sheared()) fmt::format_to(std::back_inserter(out), ", shear {:.17g}", p.box.shear);
  fmt::format_to(std::back_inserter(out), "\n\n{} atoms\n{} atom types\n\n", n, kinds.sizes.size());
  fmt::format_to(std::back_inserter(out), "0 {0:.17g} xlo xhi\n0 {0:.17g} ylo yhi\n", side);
  if constexpr (D == 3)
    fmt::format_to(std::back_inserter(out), "0 {:.17g} zlo zhi\n", side);
  else
    fmt::format_to(std::back_inserter(out), "-0.5 0.5 zlo zhi\n");
  // LAMMPS's triclinic box: the second edge vector is (xy, L, 0).
  if (p.box.sheared()) fmt::format_to(std::back_inserter(out), "{:.17g} 0 0 xy xz yz\n", p.box.shear * side);
  fmt::format_to(std::back_inserter(out), "\nAtoms # sphere\n\n");
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double d = p.diameters[k];
    if (!(d > 0.0) || !std::isfinite(d))
      throw RunError(fmt::format("cannot write LAMMPS data: diameters[{}] is {}", i, d));
    const int type = kinds.of(d) + 1;
    const Vec<D> x = p.box.wrap(p.positions[k]);
    for (int a = 0; a < D; ++a) require_finite_for_data(x[a], fmt::format("positions[{}][{}]", i, a));
    // read_data sets the mass to density x 4 pi r^3 / 3, in 2D as in 3D.
    const double density = 6.0 / (std::numbers::pi * d * d * d);
    if (!(density > 0.0) || !std::isfinite(density))  // d beyond about 1e-102 to 1e102
      throw RunError(
          fmt::format("cannot write LAMMPS data: diameters[{}] is {}, whose unit-mass "
                      "density 6 / (pi d^3) is {}",
                      i, d, density));
    fmt::format_to(std::back_inserter(out), "{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, type, d,
                   density, x[0], x[1], D == 3 ? x[D - 1] : 0.0);
  }
  return fmt::to_string(out);
}

template <int D>
void write_lammps_data(const std::filesystem::path& path, const Packing<D>& p) {
  write_file_atomically(path, to_lammps_data(p));
}

namespace {

using text::quote;

class DataReader {
 public:
  explicit DataReader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(fmt::format("{}: {}", source_, message));
  }
  [[noreturn]] void fail(std::size_t line, const std::string& message) const {
    throw InputError(fmt::format("{}: line {}: {}", source_, line, message));
  }

  // name: the field's name in a message, or a function making it (formatted on failure only).
  template <class Name>
  double finite(std::string_view field, std::size_t line, const Name& name, bool positive) const {
    const auto x = text::number(field);
    if (!x || !std::isfinite(*x) || (positive && !(*x > 0.0)))
      fail(line, fmt::format("{} is {}, expected a finite number{}", spell(name), quote(field),
                             positive ? " > 0" : ""));
    return *x;
  }

  template <class Name>
  long long whole(std::string_view field, std::size_t line, const Name& name, long long lo,
                  long long hi) const {
    const auto v = text::integer(field);
    if (!v || *v < lo || *v > hi)
      fail(line,
           fmt::format("{} is {}, expected a whole number in [{}, {}]", spell(name), quote(field), lo, hi));
    return *v;
  }

 private:
  template <class Name>
  static std::string spell(const Name& name) {
    if constexpr (std::is_invocable_v<Name>)
      return name();
    else
      return std::string(name);
  }

  std::string source_;
};

// A line without its comment (from '#') and surrounding blanks.
std::string_view data_content(std::string_view line) {
  if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
  return text::trim(line);
}

std::string_view data_comment(std::string_view line) {
  const auto hash = line.find('#');
  return hash == std::string_view::npos ? std::string_view{} : text::trim(line.substr(hash + 1));
}

// Header lines begin with a number; section names (Atoms, Velocities, Pair Coeffs) with a letter.
bool is_data_section(std::string_view s) {
  const char c = text::lower(s.empty() ? ' ' : s.front());
  return c >= 'a' && c <= 'z';
}

// loosepack's title line, `loosepack state, dimension D`; LAMMPS itself skips the first line.
std::optional<int> data_stated_dimension(std::string_view title) {
  const auto words = text::fields(title);
  if (words.empty() || text::lowercase(words[0]) != "loosepack") return std::nullopt;
  for (std::size_t k = 0; k + 1 < words.size(); ++k)
    if (text::lowercase(words[k]) == "dimension") {
      const std::string_view w = words[k + 1];
      if (w == "2" || w == "3" || w == "2," || w == "3,") return w[0] - '0';
    }
  return std::nullopt;
}

// The shear in loosepack's title line, `loosepack state, dimension D, shear S`, as written.
std::optional<std::string_view> data_stated_shear(std::string_view title) {
  const auto words = text::fields(title);
  if (words.empty() || text::lowercase(words[0]) != "loosepack") return std::nullopt;
  for (std::size_t k = 0; k + 1 < words.size(); ++k)
    if (text::lowercase(words[k]) == "shear") {
      std::string_view w = words[k + 1];
      if (w.ends_with(',')) w.remove_suffix(1);
      return w;
    }
  return std::nullopt;
}

struct DataBounds {
  double lo = 0.0;
  double hi = 0.0;
  std::size_t line = 0;  // 0: not given
};

}  // namespace

ImportedScene parse_lammps_data(std::string_view text, const std::string& source, std::optional<int> dim) {
  const DataReader r(source);
  if (dim && *dim != 2 && *dim != 3) r.fail(fmt::format("dimension {} asked, expected 2 or 3", *dim));
  const std::vector<std::string_view> lines = text::lines(text);
  if (lines.empty()) r.fail("empty file, expected a LAMMPS data file");
  const std::optional<int> stated = data_stated_dimension(lines[0]);

  // Header: counts and box bounds, in any order, up to the first section name.
  long long atoms = -1, types = -1;
  std::size_t atoms_line = 0, types_line = 0;
  std::array<DataBounds, 3> bounds;
  double xy = 0.0;  // the tilt factor
  std::size_t tilt_line = 0;
  constexpr std::array<const char*, 3> axis_names = {"x", "y", "z"};
  std::size_t k = 1;
  for (; k < lines.size(); ++k) {
    const std::string_view s = data_content(lines[k]);
    const std::size_t line = k + 1;
    if (s.empty()) continue;
    if (is_data_section(s)) break;
    const auto f = text::fields(s);
    if (f.size() == 2 && f[1] == "atoms") {
      if (atoms_line) r.fail(line, fmt::format("a second atom count (the first on line {})", atoms_line));
      atoms = r.whole(f[0], line, "the atom count", 0, max_particles);
      atoms_line = line;
    } else if (f.size() == 3 && f[1] == "atom" && f[2] == "types") {
      if (types_line)
        r.fail(line, fmt::format("a second atom type count (the first on line {})", types_line));
      types = r.whole(f[0], line, "the atom type count", 1, max_particles);
      types_line = line;
    } else if (f.size() == 4 && f[2].size() == 3 && f[3].size() == 3 && f[2].substr(1) == "lo" &&
               f[3].substr(1) == "hi" && f[2][0] == f[3][0] &&
               std::string_view("xyz").find(f[2][0]) != std::string_view::npos) {
      const auto axis = std::string_view("xyz").find(f[2][0]);
      DataBounds& b = bounds[axis];
      const std::string name = fmt::format("{0}lo {0}hi", axis_names[axis]);
      if (b.line) r.fail(line, fmt::format("a second '{}' line (the first on line {})", name, b.line));
      b.lo = r.finite(f[0], line, fmt::format("{}lo", axis_names[axis]), false);
      b.hi = r.finite(f[1], line, fmt::format("{}hi", axis_names[axis]), false);
      if (!(b.hi > b.lo)) r.fail(line, fmt::format("{} is {} {}, expected lo < hi", name, f[0], f[1]));
      b.line = line;
    } else if (f.size() == 6 && f[3] == "xy" && f[4] == "xz" && f[5] == "yz") {
      if (tilt_line) r.fail(line, fmt::format("a second 'xy xz yz' line (the first on line {})", tilt_line));
      xy = r.finite(f[0], line, "the tilt factor xy", false);
      const double xz = r.finite(f[1], line, "the tilt factor xz", false);
      const double yz = r.finite(f[2], line, "the tilt factor yz", false);
      if (xz != 0.0 || yz != 0.0)
        r.fail(line, fmt::format("the box tilts in xz or yz (xy xz yz = {} {} {}): loosepack's box is "
                                 "square or cubic, sheared along x only (xy)",
                                 f[0], f[1], f[2]));
      tilt_line = line;
    }
    // Other header keywords (bonds, ellipsoids, extra ... per atom) do not concern spheres.
  }
  if (!atoms_line) r.fail("the header has no atom count (a line 'N atoms')");
  for (std::size_t a = 0; a < 3; ++a)
    if (!bounds[a].line) r.fail(fmt::format("the header has no '{0}lo {0}hi' line", axis_names[a]));
  if (atoms < 2) r.fail(atoms_line, fmt::format("the header says {} atoms, expected at least 2", atoms));
  // An atom line takes at least 14 bytes: a count beyond that is a corrupt header, not a
  // request for memory.
  if (static_cast<double>(atoms) > static_cast<double>(text.size()) / 14.0)
    r.fail(atoms_line, fmt::format("the header says {} atoms, more than a file of {} bytes can hold", atoms,
                                   text.size()));

  const auto n = static_cast<std::size_t>(atoms);
  std::vector<double> diameters(n, 0.0);
  std::vector<std::array<double, 3>> raw(n);
  std::vector<std::size_t> line_of(n, 0);  // 0: id not seen yet
  std::size_t atoms_section = 0;
  bool after_atoms = false;

  // Sections. Only Atoms is read; the lines of the others run up to the next section name.
  while (k < lines.size()) {
    const std::string_view s = data_content(lines[k]);
    const std::size_t line = k + 1;
    if (s.empty()) {
      ++k;
      continue;
    }
    if (!is_data_section(s)) {
      if (after_atoms)
        r.fail(line, fmt::format("an atom line beyond the header's {} atoms (line {}), or a "
                                 "section name expected: {}",
                                 atoms, atoms_line, quote(s)));
      r.fail(line, fmt::format("expected a section name, got {}", quote(s)));
    }
    after_atoms = false;
    ++k;
    if (s != "Atoms") {
      while (k < lines.size()) {
        const std::string_view t = data_content(lines[k]);
        if (!t.empty() && is_data_section(t)) break;
        ++k;
      }
      continue;
    }
    if (atoms_section)
      r.fail(line, fmt::format("a second Atoms section (the first on line {})", atoms_section));
    atoms_section = line;
    // write_data names the style after the section name; a file of another style has other columns.
    if (const auto style = text::fields(data_comment(lines[line - 1]));
        !style.empty() && style[0] != "sphere")
      r.fail(line, fmt::format("the Atoms section is of atom_style {}, expected sphere (columns id "
                               "type diameter density x y z)",
                               quote(style[0])));
    std::size_t read = 0;
    while (read < n) {
      if (k >= lines.size())
        r.fail(fmt::format("the file ends after {} of the {} atoms of line {} (truncated?)", read, atoms,
                           atoms_line));
      const std::string_view a = data_content(lines[k]);
      const std::size_t at = k + 1;
      ++k;
      if (a.empty()) continue;
      if (is_data_section(a))
        r.fail(at, fmt::format("section {} begins after {} of the {} atoms of line {}", quote(a), read, atoms,
                               atoms_line));
      const auto f = text::fields(a);
      if (f.size() != 7 && f.size() != 10)
        r.fail(at, fmt::format("{} fields, expected 7 (id type diameter density x y z) or 10 (and "
                               "three image flags)",
                               f.size()));
      const auto id = r.whole(f[0], at, "the atom id", 1, atoms);
      const auto i = static_cast<std::size_t>(id - 1);
      if (line_of[i]) r.fail(at, fmt::format("atom id {} appears twice (first on line {})", id, line_of[i]));
      line_of[i] = at;
      const auto of_atom = [id](const char* what) {
        return [what, id] { return fmt::format("{} of atom {}", what, id); };
      };
      r.whole(f[1], at, of_atom("the type"), 1, types_line ? types : max_particles);
      diameters[i] = r.finite(f[2], at, of_atom("the diameter"), true);
      r.finite(f[3], at, of_atom("the density"), true);
      for (std::size_t c = 0; c < 3; ++c) raw[i][c] = r.finite(f[4 + c], at, of_atom(axis_names[c]), false);
      if (f.size() == 10)
        for (std::size_t c = 0; c < 3; ++c)
          r.whole(
              f[7 + c], at, [&] { return fmt::format("the {} image flag of atom {}", axis_names[c], id); },
              INT_MIN, INT_MAX);
      ++read;
    }
    after_atoms = true;
  }
  if (!atoms_section) r.fail("no Atoms section");

  const double lx = bounds[0].hi - bounds[0].lo, ly = bounds[1].hi - bounds[1].lo,
               lz = bounds[2].hi - bounds[2].lo;
  const auto extents = [&] { return fmt::format("x extent {}, y extent {}, z extent {}", lx, ly, lz); };
  if (!same_data_extent(lx, ly))
    r.fail(bounds[1].line, fmt::format("the box is not square ({}): loosepack needs a square (2D) "
                                       "or cubic (3D) box",
                                       extents()));
  const bool flat = std::all_of(raw.begin(), raw.end(), [](const auto& x) { return x[2] == 0.0; });
  ImportedScene scene;
  if (dim) {
    if (stated && *stated != *dim)
      r.fail(1, fmt::format("the header says dimension {}, but dimension {} was asked", *stated, *dim));
    scene.dim = *dim;
  } else {
    scene.dim = stated ? *stated : (flat && !same_data_extent(lz, lx) ? 2 : 3);
  }
  scene.dim_stated = stated.has_value();
  if (scene.dim == 3 && !same_data_extent(lz, lx))
    r.fail(bounds[2].line, fmt::format("the box is not cubic ({}): a 3D state needs a cubic box", extents()));
  scene.side = lx;
  if (tilt_line && !(std::abs(xy) <= 0.5 * lx))
    r.fail(tilt_line, fmt::format("the tilt factor xy is {}, expected |xy| <= L / 2 = {} (a shear of at most "
                                  "1/2)",
                                  xy, 0.5 * lx));
  scene.shear = tilt_line ? shear_of_tilt(xy, lx) : 0.0;
  if (const auto stated_shear = data_stated_shear(lines[0])) {
    const auto s = text::number(*stated_shear);
    if (!s || !std::isfinite(*s) || !(std::abs(*s) <= 0.5))
      r.fail(1, fmt::format("the title's shear is {}, expected a finite number in [-0.5, 0.5]",
                            quote(*stated_shear)));
    if (std::abs(*s * lx - xy) > data_extent_tolerance * lx)
      r.fail(1, fmt::format("the title says shear {}, but the box has the tilt xy = {} (shear {})", *stated_shear,
                            xy, xy / lx));
    scene.shear = *s;
  }
  scene.diameters = std::move(diameters);
  scene.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      if (c == 2 && scene.dim == 2) {
        if (raw[i][2] != 0.0)
          r.fail(line_of[i], fmt::format("z of atom {} is {}, but a 2D state has z = 0", i + 1, raw[i][2]));
        scene.positions[i][2] = 0.0;
        continue;
      }
      const double x = raw[i][c] - bounds[c].lo;
      // Folding back from millions of boxes away would keep few significant bits.
      if (std::abs(x) > 1e6 * lx)
        r.fail(line_of[i], fmt::format("{} of atom {} is {}, more than 1e6 box sides from the box",
                                       axis_names[c], i + 1, raw[i][c]));
      scene.positions[i][c] = x;
    }
  }
  return scene;
}

ImportedScene read_lammps_data(const std::filesystem::path& path, std::optional<int> dim) {
  return parse_lammps_data(text::read_file(path, "a LAMMPS data file"), path.string(), dim);
}

template std::string to_lammps_data<2>(const Packing<2>&);
template std::string to_lammps_data<3>(const Packing<3>&);
template void write_lammps_data<2>(const std::filesystem::path&, const Packing<2>&);
template void write_lammps_data<3>(const std::filesystem::path&, const Packing<3>&);

}  // namespace loosepack
