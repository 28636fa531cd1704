#include "loosepack/io/xyz.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "diameter_kinds.hpp"

namespace loosepack {

namespace {

// Element symbols by atomic number; ASE maps species onto these and refuses anything else.
constexpr std::array<std::string_view, 118> elements = {
    "H",  "He", "Li", "Be", "B",  "C",  "N",  "O",  "F",  "Ne", "Na", "Mg", "Al", "Si", "P",
    "S",  "Cl", "Ar", "K",  "Ca", "Sc", "Ti", "V",  "Cr", "Mn", "Fe", "Co", "Ni", "Cu", "Zn",
    "Ga", "Ge", "As", "Se", "Br", "Kr", "Rb", "Sr", "Y",  "Zr", "Nb", "Mo", "Tc", "Ru", "Rh",
    "Pd", "Ag", "Cd", "In", "Sn", "Sb", "Te", "I",  "Xe", "Cs", "Ba", "La", "Ce", "Pr", "Nd",
    "Pm", "Sm", "Eu", "Gd", "Tb", "Dy", "Ho", "Er", "Tm", "Yb", "Lu", "Hf", "Ta", "W",  "Re",
    "Os", "Ir", "Pt", "Au", "Hg", "Tl", "Pb", "Bi", "Po", "At", "Rn", "Fr", "Ra", "Ac", "Th",
    "Pa", "U",  "Np", "Pu", "Am", "Cm", "Bk", "Cf", "Es", "Fm", "Md", "No", "Lr", "Rf", "Db",
    "Sg", "Bh", "Hs", "Mt", "Ds", "Rg", "Cn", "Nh", "Fl", "Mc", "Lv", "Ts", "Og"};

// Single letters first (alphabetical: B, C, F, H, ...), then two-letter symbols.
std::vector<std::string_view> species_order() {
  std::vector<std::string_view> order(elements.begin(), elements.end());
  std::stable_sort(order.begin(), order.end(), [](std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return a.size() < b.size();
    return a.size() == 1 && a < b;
  });
  return order;
}

}  // namespace

std::string xyz_species_name(int index) {
  static const std::vector<std::string_view> order = species_order();
  // Beyond 118 kinds (continuous polydispersity) the radius column carries the size.
  if (index < 0 || index >= static_cast<int>(order.size())) return "X";
  return std::string(order[static_cast<std::size_t>(index)]);
}

template <int D>
std::string to_extended_xyz(const Packing<D>& p) {
  if (!(std::abs(p.box.shear) <= 0.5))
    throw RunError(fmt::format("cannot write extended XYZ: box shear is {}, outside [-0.5, 0.5]", p.box.shear));
  const DiameterKinds kinds = diameter_kinds(p.diameters);
  const double side = p.box.side;
  // A 2D scene is a layer one particle thick, periodic in x and y only.
  const double lz = D == 3 ? side : (kinds.sizes.empty() ? 1.0 : kinds.sizes.back());

  std::string out = fmt::format("{}\n", p.size());
  // The lattice vectors are the rows; a sheared box tilts the second, (shear L, L, 0), and
  // states its shear as well (the tilt alone does not always give it back to the bit).
  const std::string tilt = p.box.sheared() ? fmt::format("{:.17g}", p.box.shear * side) : "0";
  out += fmt::format(
      "Lattice=\"{0:.17g} 0 0 {1} {0:.17g} 0 0 0 {2:.17g}\" "
      "Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"{3}\"",
      side, tilt, lz, D == 3 ? "T T T" : "T T F");
  if (p.box.sheared()) out += fmt::format(" shear={:.17g}", p.box.shear);
  out += "\n";
  for (int i = 0; i < p.size(); ++i) {
    const double d = p.diameters[static_cast<std::size_t>(i)];
    const Vec<D> x = p.box.wrap(p.positions[static_cast<std::size_t>(i)]);
    const double z = D == 3 ? x[D - 1] : 0.0;
    out += fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g}\n", xyz_species_name(kinds.of(d)),
                       x[0], x[1], z, 0.5 * d);
  }
  return out;
}

template <int D>
void write_xyz(const std::filesystem::path& path, const Packing<D>& p) {
  write_file_atomically(path, to_extended_xyz(p));
}

template std::string to_extended_xyz<2>(const Packing<2>&);
template std::string to_extended_xyz<3>(const Packing<3>&);
template void write_xyz<2>(const std::filesystem::path&, const Packing<2>&);
template void write_xyz<3>(const std::filesystem::path&, const Packing<3>&);

}  // namespace loosepack
