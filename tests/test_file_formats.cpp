// The formats of other tools: LAMMPS data (read and written), LAMMPS dump (written) and
// extended XYZ (read; written by io/xyz.hpp).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/energy/system.hpp"
#include "loosepack/io/lammps_data.hpp"
#include "loosepack/io/lammps_dump.hpp"
#include "loosepack/io/xyz.hpp"

using namespace loosepack;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

struct FormatsTempDir {
  fs::path path;
  FormatsTempDir() {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("loosepack_formats_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~FormatsTempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool bits_equal(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

std::vector<std::string> text_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> words_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

// text with its only occurrence of `from` with_replaced.
std::string with_replaced(const std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  REQUIRE(text.find(from, at + 1) == std::string::npos);
  return text.substr(0, at) + to + text.substr(at + from.size());
}

// A bidisperse packing with awkward doubles: the largest position below L, a zero, 0.1 + 0.2
// and a diameter one ulp above 1.
template <int D>
Packing<D> awkward_packing(std::uint64_t seed) {
  std::vector<double> diameters(40, 1.0);
  for (std::size_t k = 0; k < diameters.size(); k += 2) diameters[k] = 1.4;
  diameters[3] = 1.0 + 0x1p-52;
  Packing<D> p = random_packing<D>(diameters, 0.5, seed);
  p.positions[0][0] = std::nextafter(p.box.side, 0.0);
  p.positions[1][D - 1] = 0.0;
  p.positions[2][0] = 0.1 + 0.2;
  return p;
}

// awkward_packing in a sheared box, positions wrapped into the tilted cell.
template <int D>
Packing<D> sheared_packing(std::uint64_t seed, double shear) {
  Packing<D> p = awkward_packing<D>(seed);
  p.box.shear = shear;
  for (auto& x : p.positions) x = p.box.wrap(x);
  return p;
}

// A shear near `from` that the tilt shear * side alone does not give back: the tilt
// divided by the side is another double.
double shear_lost_in_the_tilt(double side, double from) {
  for (double s = from; s < 0.5; s = std::nextafter(s + 1e-4, 1.0))
    if ((s * side) / side != s) return s;
  for (double s = 0.01; s < from; s = std::nextafter(s + 1e-4, 1.0))
    if ((s * side) / side != s) return s;
  FAIL("no shear in (0, 0.5) loses bits in the tilt for L = " << side);
  return from;
}

template <int D>
void check_same_packing(const Packing<D>& q, const Packing<D>& p) {
  CHECK(bits_equal(q.box.side, p.box.side));
  CHECK(bits_equal(q.box.shear, p.box.shear));
  REQUIRE(q.size() == p.size());
  int mismatches = 0;
  for (std::size_t i = 0; i < p.diameters.size(); ++i) {
    if (!bits_equal(q.diameters[i], p.diameters[i])) ++mismatches;
    for (int k = 0; k < D; ++k)
      if (!bits_equal(q.positions[i][k], p.positions[i][k])) ++mismatches;
  }
  CHECK(mismatches == 0);
}

using ParseText = std::function<ImportedScene(const std::string&)>;

// The message of the InputError that parse throws; fails if none is thrown.
std::string parse_error_message(const ParseText& parse, const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL("no InputError for\n" << text);
  return {};
}

}  // namespace

// ---------------------------------------------------------------------------------------
// LAMMPS data

TEMPLATE_TEST_CASE_SIG("a state written as LAMMPS data reads back bit for bit", "[io]", ((int D), D), 2, 3) {
  const Packing<D> p = awkward_packing<D>(3 + D);
  const std::string text = to_lammps_data(p);
  const auto lines = text_lines(text);
  REQUIRE(lines.size() == 11 + 40);
  CHECK(lines[0] == fmt::format("loosepack state, dimension {}", D));
  CHECK(lines[2] == "40 atoms");
  CHECK(lines[3] == "3 atom types");
  CHECK(lines[9] == "Atoms # sphere");
  if constexpr (D == 2) CHECK(lines[7] == "-0.5 0.5 zlo zhi");
  // Types smallest diameter first; unit masses as LAMMPS computes them, in 2D as in 3D.
  for (int i = 0; i < 4; ++i) {
    const auto w = words_of(lines[static_cast<std::size_t>(11 + i)]);
    REQUIRE(w.size() == 7);
    CHECK(w[0] == std::to_string(i + 1));
    CHECK(w[1] == (i == 3 ? "2" : i % 2 == 0 ? "3" : "1"));
    const double d = std::stod(w[2]), density = std::stod(w[3]);
    CHECK(density * 4.0 * std::numbers::pi / 3.0 * std::pow(0.5 * d, 3) == Approx(1.0).epsilon(1e-15));
    if constexpr (D == 2) CHECK(w[6] == "0");
  }

  const ImportedScene scene = parse_lammps_data(text, "p.data");
  CHECK(scene.dim == D);
  CHECK(scene.dim_stated);
  const Packing<D> q = to_packing<D>(scene);
  check_same_packing(q, p);
  CHECK(q.mu == 0.0);
  CHECK(q.kn == 1.0);
  CHECK(q.kt == 1.0);
  CHECK(q.springs.empty());
  const Packing<D> r = to_packing<D>(scene, Material{0.5, 2.0, 1.5});
  CHECK(r.mu == 0.5);
  CHECK(r.kn == 2.0);
  CHECK(r.kt == 1.5);

  // Without loosepack's title (as LAMMPS's write_data leaves it) the dimension is inferred.
  const std::string foreign = "LAMMPS data file via write_data" + text.substr(text.find('\n'));
  const ImportedScene inferred = parse_lammps_data(foreign, "foreign.data");
  CHECK(inferred.dim == D);
  CHECK_FALSE(inferred.dim_stated);
  check_same_packing(to_packing<D>(inferred), p);

  FormatsTempDir dir;
  write_lammps_data(dir.path / "p.data", p);
  CHECK(read_text(dir.path / "p.data") == text);
  check_same_packing(to_packing<D>(read_lammps_data(dir.path / "p.data")), p);
}

TEST_CASE("an unsheared state is written as LAMMPS data and extended XYZ as before", "[io]") {
  Packing<2> p;
  p.box.side = 4.0;
  p.diameters = {1.0, 1.4};
  p.positions = {Vec<2>(0.5, 0.5), Vec<2>(3.25, 1.0)};
  const auto density = [](double d) { return fmt::format("{:.17g}", 6.0 / (std::numbers::pi * d * d * d)); };
  CHECK(to_lammps_data(p) == "loosepack state, dimension 2\n\n2 atoms\n2 atom types\n\n0 4 xlo xhi\n0 4 ylo yhi\n"
                             "-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n1 1 1 " + density(1.0) +
                                 " 0.5 0.5 0\n2 2 1.3999999999999999 " + density(1.4) + " 3.25 1 0\n");
  CHECK(to_extended_xyz(p) == "2\nLattice=\"4 0 0 0 4 0 0 0 1.3999999999999999\" "
                              "Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T F\"\n"
                              "B 0.5 0.5 0 0.5\nC 3.25 1 0 0.69999999999999996\n");
  CHECK(parse_lammps_data(to_lammps_data(p), "p.data").shear == 0.0);
  CHECK(parse_extended_xyz(to_extended_xyz(p), "p.xyz").shear == 0.0);
}

TEMPLATE_TEST_CASE_SIG("a sheared state written as LAMMPS data reads back bit for bit", "[io]", ((int D), D), 2, 3) {
  const double side = awkward_packing<D>(3 + D).box.side;
  for (const double shear : {0.25, -0.5, 0.5, shear_lost_in_the_tilt(side, 0.1), -shear_lost_in_the_tilt(side, 0.3)}) {
    const Packing<D> p = sheared_packing<D>(3 + D, shear);
    const std::string text = to_lammps_data(p);
    const auto lines = text_lines(text);
    REQUIRE(lines.size() == 12 + 40);
    CHECK(lines[0] == fmt::format("loosepack state, dimension {}, shear {:.17g}", D, shear));
    CHECK(lines[7] == (D == 2 ? std::string("-0.5 0.5 zlo zhi") : fmt::format("0 {:.17g} zlo zhi", side)));
    CHECK(lines[8] == fmt::format("{:.17g} 0 0 xy xz yz", shear * side));
    CHECK(lines[10] == "Atoms # sphere");

    const ImportedScene scene = parse_lammps_data(text, "p.data");
    CHECK(scene.dim == D);
    CHECK(bits_equal(scene.shear, shear));
    check_same_packing(to_packing<D>(scene), p);

    // Without loosepack's title the shear comes from the tilt: the shear, or a neighbour
    // of it whose tilt is the same double, so that the tilt written again is the same. (Its
    // positions, wrapped with that neighbour, may move by rounding.)
    const std::string foreign = "LAMMPS data file via write_data" + text.substr(text.find('\n'));
    const ImportedScene tilted = parse_lammps_data(foreign, "foreign.data");
    CHECK(tilted.dim == D);
    CHECK(bits_equal(tilted.shear * side, shear * side));
    CHECK(std::abs(tilted.shear - shear) <= 0x1p-53);
    const Packing<D> q = to_packing<D>(tilted);
    CHECK(text_lines(to_lammps_data(q)).at(8) == lines[8]);
    double moved = 0.0;
    for (std::size_t i = 0; i < p.positions.size(); ++i)
      moved = std::max(moved, q.box.minimum_image(q.positions[i] - p.positions[i]).norm());
    CHECK(moved <= 1e-14 * side);

    FormatsTempDir dir;
    write_lammps_data(dir.path / "p.data", p);
    CHECK(read_text(dir.path / "p.data") == text);
    check_same_packing(to_packing<D>(read_lammps_data(dir.path / "p.data")), p);
  }
}

TEST_CASE("a LAMMPS data file with an xy tilt reads as a sheared box", "[io]") {
  const std::string text = R"(LAMMPS data file via write_data

2 atoms
1 atom types

-2 2 xlo xhi
-2 2 ylo yhi
-2 2 zlo zhi
-1 0 0 xy xz yz

Atoms # sphere

1 1 1 1.909859317102744 -1.5 -1.5 -1.5
2 1 1 1.909859317102744 -2.5 1.5 0
)";
  const ImportedScene scene = parse_lammps_data(text, "tilted.data");
  CHECK(scene.shear == -0.25);
  const Packing<3> p = to_packing<3>(scene);
  CHECK(p.box.shear == -0.25);
  CHECK(p.positions[0] == Vec<3>(0.5, 0.5, 0.5));
  CHECK(p.positions[1] == Vec<3>(-0.5, 3.5, 2.0));  // inside the cell: x in [-y / 4, 4 - y / 4)
}

TEST_CASE("a LAMMPS write_data file with other sections, image flags and an offset box reads", "[io]") {
  // As LAMMPS writes it (29 Sep 2021), plus a Masses section and comments; ids out of order.
  const std::string text = R"(LAMMPS data file via write_data, version 29 Sep 2021, timestep = 2000

4 atoms
2 atom types
0 bonds

-2 2 xlo xhi
-2 2 ylo yhi
-2 2 zlo zhi

Masses

1 1
2 1

Atoms # sphere

3 2 1.4 0.6960128706642654 1.5 -1.5 0.25 0 0 1
1 1 1 1.909859317102744 -1.5 -1.5 -1.5 0 0 0
4 2 1.4 0.6960128706642654 2.5 0 0 -1 0 0   # beyond xhi: wrapped
2 1 1 1.909859317102744 -0.625 -1.5 -1.5 1 2 3

Velocities

1 0 0 0 0 0 0
2 0 0 0 0 0 0
3 0 0 0 0 0 0
4 0 0 0 0 0 0
)";
  const ImportedScene scene = parse_lammps_data(text, "lammps.data");
  CHECK(scene.dim == 3);
  CHECK_FALSE(scene.dim_stated);
  const Packing<3> p = to_packing<3>(scene);
  CHECK(p.box.side == 4.0);
  CHECK(p.diameters == std::vector<double>{1.0, 1.0, 1.4, 1.4});
  CHECK(p.positions[0] == Vec<3>(0.5, 0.5, 0.5));
  CHECK(p.positions[1] == Vec<3>(1.375, 0.5, 0.5));
  CHECK(p.positions[2] == Vec<3>(3.5, 0.5, 2.25));
  CHECK(p.positions[3] == Vec<3>(0.5, 2.0, 2.0));

  // 2D as LAMMPS writes it: z = 0, a z range of its own; Windows line ends too.
  std::string flat = R"(LAMMPS data file via write_data, version 29 Sep 2021, timestep = 0

2 atoms
2 atom types

0 5 xlo xhi
0 5 ylo yhi
-0.5 0.5 zlo zhi

Atoms # sphere

1 1 1 1.909859317102744 1 1 0 0 0 0
2 2 1.4 0.6960128706642654 2.1 1 0 0 0 0

Velocities

1 0 0 0 0 0 0
2 0 0 0 0 0 0
)";
  std::string crlf;
  for (char c : flat) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  for (const std::string& t : {flat, crlf}) {
    const ImportedScene s = parse_lammps_data(t, "flat.data");
    CHECK(s.dim == 2);
    const Packing<2> q = to_packing<2>(s);
    CHECK(q.box.side == 5.0);
    CHECK(q.positions[1] == Vec<2>(2.1, 1.0));
    CHECK(q.diameters[1] == 1.4);
  }
  // Asked for, the dimension overrides the inference.
  CHECK(parse_lammps_data(flat, "flat.data", 2).dim == 2);
  CHECK_THROWS_WITH(parse_lammps_data(flat, "flat.data", 3), Contains("not cubic"));
}

TEST_CASE("malformed LAMMPS data files are refused with the file, line and value named", "[io]") {
  const std::string base = R"(LAMMPS data file

4 atoms
2 atom types

0 4 xlo xhi
0 4 ylo yhi
0 4 zlo zhi

Atoms # sphere

1 1 1 1.9098593171027440 0.5 0.5 0.5
2 1 1 1.9098593171027440 1.4 0.5 0.5
3 2 1.4 0.69601287066426538 3 3 3
4 1 1 1.9098593171027440 0.5 2.5 0.5

Velocities

1 0 0 0 0 0 0
)";
  const ParseText parse = [](const std::string& t) { return parse_lammps_data(t, "bad.data"); };
  REQUIRE(parse(base).dim == 3);
  struct Case {
    const char* what;
    std::function<std::string(const std::string&)> change;
    std::vector<std::string> expected;  // substrings of the message
  };
  const auto swap = [](const char* from, const char* to) {
    return [from, to](const std::string& t) { return with_replaced(t, from, to); };
  };
  const std::vector<Case> cases = {
      {"empty file", [](const std::string&) { return std::string(); }, {"bad.data", "empty file"}},
      {"no Atoms section", [](const std::string& t) { return t.substr(0, t.find("Atoms")); }, {"no Atoms section"}},
      {"no atom count", swap("4 atoms\n", ""), {"no atom count"}},
      {"atom count not whole", swap("4 atoms", "4.5 atoms"), {"line 3", "atom count", "'4.5'"}},
      {"atom count twice", swap("2 atom types", "4 atoms"), {"line 4", "second atom count"}},
      {"one atom", swap("4 atoms", "1 atoms"), {"line 3", "1 atoms", "at least 2"}},
      {"atom count beyond the file", swap("4 atoms", "99999999 atoms"), {"99999999 atoms", "bytes"}},
      {"no ylo yhi", swap("0 4 ylo yhi\n", ""), {"no 'ylo yhi' line"}},
      {"xhi not a number", swap("0 4 xlo", "0 abc xlo"), {"line 6", "xhi", "'abc'"}},
      {"xhi below xlo", swap("0 4 xlo", "4 0 xlo"), {"line 6", "lo < hi"}},
      {"box not square", swap("0 4 ylo", "0 5 ylo"), {"not square", "x extent 4", "y extent 5"}},
      {"box not cubic", swap("0 4 zlo", "0 4.5 zlo"), {"not cubic", "z extent 4.5"}},
      {"xz tilt", swap("0 4 zlo zhi\n", "0 4 zlo zhi\n0 0.5 0 xy xz yz\n"),
       {"line 9", "tilts in xz or yz", "xy xz yz = 0 0.5 0", "along x only"}},
      {"yz tilt with xy", swap("0 4 zlo zhi\n", "0 4 zlo zhi\n1 0 -0.5 xy xz yz\n"), {"line 9", "1 0 -0.5"}},
      {"xy tilt beyond L / 2", swap("0 4 zlo zhi\n", "0 4 zlo zhi\n2.0000000000000004 0 0 xy xz yz\n"),
       {"line 9", "tilt factor xy is 2.0000000000000004", "|xy| <= L / 2 = 2"}},
      {"NaN xy tilt", swap("0 4 zlo zhi\n", "0 4 zlo zhi\n-nan 0 0 xy xz yz\n"),
       {"line 9", "the tilt factor xy is '-nan'", "finite"}},
      {"inf xz tilt", swap("0 4 zlo zhi\n", "0 4 zlo zhi\n0 -inf 0 xy xz yz\n"),
       {"line 9", "the tilt factor xz is '-inf'", "finite"}},
      {"two tilt lines", swap("0 4 zlo zhi\n", "0 4 zlo zhi\n1 0 0 xy xz yz\n1 0 0 xy xz yz\n"),
       {"line 10", "a second 'xy xz yz' line"}},
      {"a title shear beyond 1/2", swap("LAMMPS data file", "loosepack state, dimension 3, shear 0.75"),
       {"line 1", "the title's shear is '0.75'", "[-0.5, 0.5]"}},
      {"a NaN title shear", swap("LAMMPS data file", "loosepack state, dimension 3, shear nan"),
       {"line 1", "the title's shear is 'nan'"}},
      {"a title shear without the tilt", swap("LAMMPS data file", "loosepack state, dimension 3, shear 0.25"),
       {"line 1", "title says shear 0.25", "tilt xy = 0"}},
      {"another atom style", swap("Atoms # sphere", "Atoms # atomic"), {"line 10", "atom_style 'atomic'"}},
      {"too few atom lines, then a section", swap("4 1 1 1.9098593171027440 0.5 2.5 0.5\n", ""),
       {"line 16", "'Velocities' begins after 3 of the 4 atoms"}},
      {"truncated", [](const std::string& t) { return t.substr(0, t.find("3 2 1.4")); },
       {"ends after 2 of the 4 atoms", "truncated"}},
      {"cut inside an atom line", [](const std::string& t) { return t.substr(0, t.find("3 2 1.4") + 9); },
       {"line 14", "4 fields, expected 7"}},
      {"an atom line too many", swap("\nVelocities", "5 1 1 1 1 1 1\n\nVelocities"),
       {"line 16", "beyond the header's 4 atoms"}},
      {"too few fields", swap("1.4 0.5 0.5\n", "1.4 0.5\n"), {"line 13", "6 fields", "expected 7"}},
      {"eight fields", swap("1.4 0.5 0.5\n", "1.4 0.5 0.5 0\n"), {"line 13", "8 fields"}},
      {"NaN position", swap("1.4 0.5 0.5\n", "nan 0.5 0.5\n"), {"line 13", "x of atom 2", "'nan'", "finite"}},
      {"inf position", swap("0.5 2.5 0.5\n", "0.5 inf 0.5\n"), {"line 15", "y of atom 4", "'inf'"}},
      {"overflowing position", swap("0.5 2.5 0.5\n", "0.5 2.5 1e999\n"), {"line 15", "z of atom 4", "'1e999'"}},
      {"position far away", swap("0.5 2.5 0.5\n", "0.5 2.5 1e300\n"), {"line 15", "z of atom 4", "1e+300", "1e6 box sides"}},
      {"zero diameter", swap("3 2 1.4", "3 2 0"), {"line 14", "diameter of atom 3", "'0'", "> 0"}},
      {"negative diameter", swap("3 2 1.4", "3 2 -1.4"), {"line 14", "diameter of atom 3", "'-1.4'"}},
      {"inf diameter", swap("3 2 1.4", "3 2 inf"), {"line 14", "diameter of atom 3", "'inf'"}},
      {"NaN density", swap("0.69601287066426538", "nan"), {"line 14", "density of atom 3", "'nan'"}},
      {"zero density", swap("0.69601287066426538", "0"), {"line 14", "density of atom 3"}},
      {"repeated id", swap("4 1 1 1.9098593171027440 0.5 2.5", "2 1 1 1.9098593171027440 0.5 2.5"),
       {"line 15", "atom id 2 appears twice", "first on line 13"}},
      {"id beyond N", swap("4 1 1 1.9098593171027440 0.5 2.5", "7 1 1 1.9098593171027440 0.5 2.5"),
       {"line 15", "atom id", "'7'", "[1, 4]"}},
      {"id zero", swap("1 1 1 1.9098593171027440 0.5 0.5 0.5", "0 1 1 1.9098593171027440 0.5 0.5 0.5"),
       {"line 12", "atom id", "'0'"}},
      {"id not whole", swap("3 2 1.4", "3.0 2 1.4"), {"line 14", "atom id", "'3.0'"}},
      {"type beyond the types", swap("3 2 1.4", "3 3 1.4"), {"line 14", "type of atom 3", "'3'", "[1, 2]"}},
      {"image flag not whole", swap("1.4 0.5 0.5\n", "1.4 0.5 0.5 0 0.5 0\n"), {"line 13", "y image flag of atom 2", "'0.5'"}},
      {"2D header with z", swap("LAMMPS data file", "loosepack state, dimension 2"),
       {"line 12", "z of atom 1 is 0.5", "2D"}},
      {"second Atoms section", swap("\nVelocities", "\nAtoms\n\n1 1 1 1 0 0 0\n\nVelocities"),
       {"line 17", "second Atoms section", "line 10"}},
  };
  for (const auto& c : cases) {
    DYNAMIC_SECTION(c.what) {
      const std::string message = parse_error_message(parse, c.change(base));
      CHECK_THAT(message, Contains("bad.data"));
      for (const auto& part : c.expected) CHECK_THAT(message, Contains(part));
    }
  }

  SECTION("a loosepack 2D file with z != 0, and a dimension that contradicts the header") {
    Packing<2> p = random_packing<2>(default_diameters<2>(4), 0.3, 1);
    const std::string text = to_lammps_data(p);
    const std::string lifted = text.substr(0, text.rfind(" 0\n")) + " 0.25\n";
    CHECK_THAT(parse_error_message(parse, lifted), Contains("line 15") && Contains("z of atom 4 is 0.25") && Contains("2D"));
    CHECK_THAT(parse_error_message([](const std::string& t) { return parse_lammps_data(t, "bad.data", 3); }, text),
               Contains("header says dimension 2, but dimension 3 was asked"));
  }
}

// ---------------------------------------------------------------------------------------
// Extended XYZ

TEMPLATE_TEST_CASE_SIG("a state written as extended XYZ reads back bit for bit", "[io]", ((int D), D), 2, 3) {
  const Packing<D> p = awkward_packing<D>(11 + D);
  const std::string text = to_extended_xyz(p);
  const ImportedScene scene = parse_extended_xyz(text, "p.xyz");
  CHECK(scene.dim == D);
  const Packing<D> q = to_packing<D>(scene);
  check_same_packing(q, p);
  CHECK(q.mu == 0.0);
  CHECK(q.kt == 1.0);
  // The dimension asked for agrees.
  CHECK(parse_extended_xyz(text, "p.xyz", D).dim == D);

  FormatsTempDir dir;
  write_xyz(dir.path / "p.xyz", p);
  check_same_packing(to_packing<D>(read_extended_xyz(dir.path / "p.xyz")), p);
}

TEMPLATE_TEST_CASE_SIG("a sheared state written as extended XYZ reads back bit for bit", "[io]", ((int D), D), 2,
                       3) {
  const double side = awkward_packing<D>(11 + D).box.side;
  for (const double shear : {-0.25, 0.5, shear_lost_in_the_tilt(side, 0.2)}) {
    const Packing<D> p = sheared_packing<D>(11 + D, shear);
    const std::string text = to_extended_xyz(p);
    const std::string line2 = text_lines(text).at(1);
    const std::string l = fmt::format("{:.17g}", side);
    CHECK(line2.starts_with(fmt::format("Lattice=\"{0} 0 0 {1:.17g} {0} 0 0 0 ", l, shear * side)));
    CHECK(line2.ends_with(fmt::format(" shear={:.17g}", shear)));
    const ImportedScene scene = parse_extended_xyz(text, "p.xyz");
    CHECK(scene.dim == D);
    CHECK(bits_equal(scene.shear, shear));
    check_same_packing(to_packing<D>(scene), p);

    // Without the shear key (as ASE may write it back), from the tilt.
    const std::string bare = with_replaced(text, fmt::format(" shear={:.17g}", shear), "");
    const ImportedScene tilted = parse_extended_xyz(bare, "ase.xyz");
    CHECK(bits_equal(tilted.shear * side, shear * side));
    CHECK(to_extended_xyz(to_packing<D>(tilted)).starts_with(text.substr(0, text.find(" shear="))));

    FormatsTempDir dir;
    write_xyz(dir.path / "p.xyz", p);
    check_same_packing(to_packing<D>(read_extended_xyz(dir.path / "p.xyz")), p);
  }
  // A tilt as another program writes it.
  const std::string ase =
      "2\nLattice=\"4.0 0.0 0.0 1.0 4.0 0.0 0.0 0.0 4.0\" Properties=species:S:1:pos:R:3:radii:R:1\n"
      "H 0.5 0.5 0.5 0.5\nH 0.0 3.5 0.5 0.5\n";
  const Packing<3> q = to_packing<3>(parse_extended_xyz(ase, "ase.xyz"));
  CHECK(q.box.shear == 0.25);
  CHECK(q.positions[1] == Vec<3>(4.0, 3.5, 0.5));  // inside the cell: x in [y / 4, 4 + y / 4)
}

TEST_CASE("extended XYZ as ASE and OVITO write it reads", "[io]") {
  SECTION("ASE: radii, extra columns, other keys") {
    const std::string text =
        "3\n"
        "Lattice=\"5.0 0.0 0.0 0.0 5.0 0.0 0.0 0.0 5.0\" "
        "Properties=species:S:1:pos:R:3:radii:R:1:forces:R:3:tags:I:1:fixed:L:1 energy=-1.5 "
        "comment=\"a \\\"quoted\\\" word\" flag pbc=\"T T T\"\n"
        "H        0.50000000       0.50000000       0.50000000       0.50000000  0.1 0.2 0.3 7 T\n"
        "He       1.40000000       0.50000000       0.50000000       0.50000000  0 0 0 -2 F\n"
        "Li       3.00000000       6.00000000      -1.00000000       0.70000000  1e-3 nan 0 0 True\n";
    const ImportedScene s = parse_extended_xyz(text, "ase.xyz");
    CHECK(s.dim == 3);
    const Packing<3> p = to_packing<3>(s);
    CHECK(p.box.side == 5.0);
    CHECK(p.diameters == std::vector<double>{1.0, 1.0, 1.4});
    CHECK(p.positions[1] == Vec<3>(1.4, 0.5, 0.5));
    CHECK(p.positions[2] == Vec<3>(3.0, 1.0, 4.0));  // wrapped
  }
  SECTION("OVITO: capitalised names, an origin, a diameter column, lower-case keys") {
    const std::string text =
        "2\n"
        "lattice=\"4 0 0 0 4 0 0 0 4\" origin=\"-2 -2 -2\" "
        "properties=id:I:1:Pos:R:3:Diameter:R:1 Time=10\n"
        "1 -1.5 -1.5 -1.5 1\n"
        "2 0 1.5 -0.5 1.4\n";
    const Packing<3> p = to_packing<3>(parse_extended_xyz(text, "ovito.xyz"));
    CHECK(p.diameters == std::vector<double>{1.0, 1.4});
    CHECK(p.positions[0] == Vec<3>(0.5, 0.5, 0.5));
    CHECK(p.positions[1] == Vec<3>(2.0, 3.5, 1.5));
  }
  SECTION("2D: pbc T T F, or z = 0 with a z cell of its own") {
    const std::string layer =
        "2\n"
        "Lattice=\"6 0 0 0 6 0 0 0 1.4\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T F\"\n"
        "B 1 1 0 0.5\n"
        "C 2.1 1 0 0.7\n";
    const ImportedScene a = parse_extended_xyz(layer, "layer.xyz");
    CHECK(a.dim == 2);
    CHECK(to_packing<2>(a).positions[1] == Vec<2>(2.1, 1.0));
    const ImportedScene b = parse_extended_xyz(with_replaced(layer, " pbc=\"T T F\"", ""), "layer.xyz");
    CHECK(b.dim == 2);
    // Asked for 3D, the z cell must be cubic.
    CHECK_THROWS_WITH(parse_extended_xyz(layer, "layer.xyz", 3), Contains("not cubic"));
  }
}

TEST_CASE("malformed extended XYZ files are refused with the file, line and value named", "[io]") {
  const std::string base =
      "4\n"
      "Lattice=\"4 0 0 0 4 0 0 0 4\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T T\"\n"
      "B 0.5 0.5 0.5 0.5\n"
      "B 1.4 0.5 0.5 0.5\n"
      "C 3 3 3 0.7\n"
      "B 0.5 2.5 0.5 0.5\n";
  const ParseText parse = [](const std::string& t) { return parse_extended_xyz(t, "bad.xyz"); };
  REQUIRE(parse(base).dim == 3);
  struct Case {
    const char* what;
    std::function<std::string(const std::string&)> change;
    std::vector<std::string> expected;
  };
  const auto swap = [](const char* from, const char* to) {
    return [from, to](const std::string& t) { return with_replaced(t, from, to); };
  };
  const std::vector<Case> cases = {
      {"empty file", [](const std::string&) { return std::string(); }, {"empty file"}},
      {"count not a number", swap("4\n", "four\n"), {"line 1", "atom count", "'four'"}},
      {"count one", swap("4\n", "1\n"), {"line 1", "atom count", "'1'"}},
      {"count beyond the file", swap("4\n", "4000\n"), {"line 1", "4000 atoms", "bytes"}},
      {"no comment line", [](const std::string&) { return std::string("4\n"); }, {"ends after line 1"}},
      {"no Lattice", swap("Lattice=\"4 0 0 0 4 0 0 0 4\" ", ""), {"line 2", "no Lattice"}},
      {"Lattice with 8 entries", swap("4 0 0 0 4 0 0 0 4", "4 0 0 0 4 0 0 0"), {"Lattice", "8 entries", "expected 9"}},
      {"Lattice with NaN", swap("4 0 0 0 4 0 0 0 4", "4 0 0 0 nan 0 0 0 4"), {"Lattice", "entry 5", "'nan'"}},
      {"Lattice not diagonal", swap("4 0 0 0 4 0 0 0 4", "4 0.5 0 0 4 0 0 0 4"),
       {"Lattice=\"4 0.5 0 0 4 0 0 0 4\"", "not diagonal"}},
      {"Lattice tilted in yz", swap("4 0 0 0 4 0 0 0 4", "4 0 0 0 4 0 0 0.5 4"), {"Lattice=\"4 0 0 0 4 0 0 0.5 4\"", "not diagonal"}},
      {"Lattice tilted in xz", swap("4 0 0 0 4 0 0 0 4", "4 0 0 1 4 0 0.5 0 4"), {"not diagonal"}},
      {"Lattice tilted beyond L / 2", swap("4 0 0 0 4 0 0 0 4", "4 0 0 -2.5 4 0 0 0 4"),
       {"line 2", "the tilt xy) is -2.5", "|xy| <= L / 2 = 2"}},
      {"shear beyond 1/2", swap("pbc=\"T T T\"", "pbc=\"T T T\" shear=0.6"), {"line 2", "shear='0.6'", "[-0.5, 0.5]"}},
      {"shear NaN", swap("pbc=\"T T T\"", "pbc=\"T T T\" shear=nan"), {"line 2", "shear='nan' is not a finite number"}},
      {"shear without the tilt", swap("pbc=\"T T T\"", "pbc=\"T T T\" shear=0.25"),
       {"line 2", "shear=0.25 disagrees with Lattice=\"4 0 0 0 4 0 0 0 4\"", "shear of 0"}},
      {"Lattice not square", swap("4 0 0 0 4 0 0 0 4", "4 0 0 0 5 0 0 0 4"), {"Lattice=\"4 0 0 0 5 0 0 0 4\"", "not square"}},
      {"Lattice not cubic", swap("4 0 0 0 4 0 0 0 4", "4 0 0 0 4 0 0 0 4.5"), {"Lattice=\"4 0 0 0 4 0 0 0 4.5\"", "not cubic"}},
      {"Lattice negative", swap("4 0 0 0 4 0 0 0 4", "-4 0 0 0 -4 0 0 0 -4"), {"Lattice", "<= 0"}},
      {"unclosed quote", swap("pbc=\"T T T\"", "pbc=\"T T T"), {"line 2", "'pbc'", "no closing \""}},
      {"repeated key", swap("pbc=\"T T T\"", "pbc=\"T T T\" PBC=\"T T T\""), {"line 2", "'PBC' appears twice"}},
      {"pbc not periodic in x", swap("pbc=\"T T T\"", "pbc=\"F T T\""), {"pbc=\"F T T\"", "periodic in x and y"}},
      {"pbc with 2 entries", swap("pbc=\"T T T\"", "pbc=\"T T\""), {"pbc", "2 entries"}},
      {"pbc not logical", swap("pbc=\"T T T\"", "pbc=\"T T maybe\""), {"pbc", "'maybe'"}},
      {"no radius column", swap(":radius:R:1", ""), {"line 2", "no radius column", "radius, radii or diameter"}},
      {"no Properties (the default has no radius)", swap(" Properties=species:S:1:pos:R:3:radius:R:1", ""),
       {"species:S:1:pos:R:3", "no radius column"}},
      {"no pos column", swap("pos:R:3", "p:R:3"), {"no pos column"}},
      {"radius of two entries", swap("radius:R:1", "radius:R:2"), {"'radius' is R:2", "expected R:1"}},
      {"radius as an integer", swap("radius:R:1", "radius:I:1"), {"'radius' is I:1"}},
      {"both radius and diameter", swap("radius:R:1", "radius:R:1:diameter:R:1"), {"both 'radius' and 'diameter'"}},
      {"unknown column type", swap("species:S:1", "species:Q:1"), {"column 'species'", "type 'Q'"}},
      {"Properties not triples", swap("radius:R:1", "radius:R"), {"triples"}},
      {"column count zero", swap("species:S:1", "species:S:0"), {"column 'species'", "count '0'"}},
      {"duplicate column", swap("species:S:1", "pos:R:3"), {"'pos' appears twice"}},
      {"too few atom lines", [](const std::string& t) { return t.substr(0, t.rfind("B 0.5 2.5")); },
       {"ends after 3 of the 4 atoms", "truncated"}},
      {"more lines than atoms", [](const std::string& t) { return t + "B 1 1 1 0.5\n"; },
       {"line 7", "more lines than the 4 atoms"}},
      {"a second frame", [](const std::string& t) { return t + t; }, {"line 7", "one frame"}},
      {"too few fields", swap("C 3 3 3 0.7", "C 3 3 0.7"), {"line 5", "4 fields", "declares 5"}},
      {"too many fields", swap("C 3 3 3 0.7", "C 3 3 3 0.7 1"), {"line 5", "6 fields"}},
      {"NaN position", swap("C 3 3 3 0.7", "C 3 nan 3 0.7"), {"line 5", "y of atom 3", "'nan'", "finite"}},
      {"inf position", swap("C 3 3 3 0.7", "C 3 3 -inf 0.7"), {"line 5", "z of atom 3", "'-inf'"}},
      {"position not a number", swap("C 3 3 3 0.7", "C 3 x 3 0.7"), {"line 5", "'pos' of atom 3", "'x'"}},
      {"position far away", swap("C 3 3 3 0.7", "C 3e300 3 3 0.7"), {"line 5", "x of atom 3", "1e6 box sides"}},
      {"zero radius", swap("C 3 3 3 0.7", "C 3 3 3 0"), {"line 5", "radius of atom 3", "'0'", "> 0"}},
      {"negative radius", swap("C 3 3 3 0.7", "C 3 3 3 -0.7"), {"line 5", "radius of atom 3", "'-0.7'"}},
      {"NaN radius", swap("C 3 3 3 0.7", "C 3 3 3 nan"), {"line 5", "radius of atom 3", "'nan'"}},
      {"integer column not whole", [&](const std::string& t) {
         return with_replaced(with_replaced(t, "species:S:1", "species:S:1:tag:I:1"), "B 0.5 0.5 0.5 0.5", "B 1.5 0.5 0.5 0.5 0.5");
       }, {"line 3", "'tag' of atom 1", "'1.5'", "whole number"}},
      {"logical column not T or F", [&](const std::string& t) {
         return with_replaced(with_replaced(t, "species:S:1", "species:S:1:fixed:L:1"), "B 0.5 0.5 0.5 0.5", "B yes 0.5 0.5 0.5 0.5");
       }, {"line 3", "'fixed' of atom 1", "'yes'", "T or F"}},
      {"2D with z != 0", swap("pbc=\"T T T\"", "pbc=\"T T F\""), {"line 3", "z of atom 1 is 0.5", "2D"}},
  };
  for (const auto& c : cases) {
    DYNAMIC_SECTION(c.what) {
      const std::string message = parse_error_message(parse, c.change(base));
      CHECK_THAT(message, Contains("bad.xyz"));
      for (const auto& part : c.expected) CHECK_THAT(message, Contains(part));
    }
  }
}

TEST_CASE("files that cannot be read are refused with the file named", "[io]") {
  FormatsTempDir dir;
  CHECK_THROWS_WITH(read_lammps_data(dir.path / "none.data"), Contains("none.data") && Contains("no such file"));
  CHECK_THROWS_WITH(read_extended_xyz(dir.path / "none.xyz"), Contains("none.xyz") && Contains("no such file"));
  CHECK_THROWS_WITH(read_lammps_data(dir.path), Contains("is a folder"));
  CHECK_THROWS_AS(read_extended_xyz(dir.path), InputError);
  write_text(dir.path / "binary.data", std::string("\x7f" "ELF\x02\x01\x01\0\0\0", 10));
  CHECK_THROWS_AS(read_lammps_data(dir.path / "binary.data"), InputError);
  CHECK_THROWS_AS(read_extended_xyz(dir.path / "binary.data"), InputError);
}

// ---------------------------------------------------------------------------------------
// LAMMPS dump

namespace {

// One frame's fields against the packing and the System's forces at its positions.
template <int D, class T>
void check_dump_frame(const Packing<D>& p, long step) {
  System<D, T> system(p);
  const Eigen::VectorXd x = System<D, T>::coordinates_of(p);
  Eigen::VectorXd force;
  system.evaluate(x, force);

  const auto lines = text_lines(lammps_dump_frame(p, step));
  REQUIRE(lines.size() == 9 + static_cast<std::size_t>(p.size()));
  CHECK(lines[0] == "ITEM: TIMESTEP");
  CHECK(lines[1] == std::to_string(step));
  CHECK(lines[2] == "ITEM: NUMBER OF ATOMS");
  CHECK(lines[3] == std::to_string(p.size()));
  CHECK(lines[4] == "ITEM: BOX BOUNDS pp pp pp");
  const auto hi = words_of(lines[5]);
  REQUIRE(hi.size() == 2);
  CHECK(hi[0] == "0");
  CHECK(bits_equal(std::stod(hi[1]), p.box.side));
  CHECK(lines[7] == (D == 2 ? std::string("-0.5 0.5") : lines[5]));
  CHECK(lines[8] == "ITEM: ATOMS id type x y z radius fx fy fz");
  double largest = 0.0;
  int mismatches = 0;
  for (int i = 0; i < p.size(); ++i) {
    const auto w = words_of(lines[static_cast<std::size_t>(9 + i)]);
    REQUIRE(w.size() == 9);
    const auto k = static_cast<std::size_t>(i);
    if (w[0] != std::to_string(i + 1)) ++mismatches;
    if (w[1] != (p.diameters[k] == 1.0 ? "1" : "2")) ++mismatches;
    const Vec<D> wrapped = p.box.wrap(p.positions[k]);
    for (int a = 0; a < 3; ++a) {
      const double position = a < D ? wrapped[a] : 0.0;
      const double f = a < D ? force[D * i + a] : 0.0;
      if (!bits_equal(std::stod(w[static_cast<std::size_t>(2 + a)]), position)) ++mismatches;
      if (!bits_equal(std::stod(w[static_cast<std::size_t>(6 + a)]), f)) ++mismatches;
      largest = std::max(largest, std::abs(f));
    }
    if (!bits_equal(std::stod(w[5]), 0.5 * p.diameters[k])) ++mismatches;
  }
  CHECK(mismatches == 0);
  CHECK(largest > 0.0);  // overlapping: the forces are not all zero
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("a dump frame holds the positions, radii and contact forces", "[io]", ((int D), D), 2, 3) {
  std::vector<double> diameters(24, 1.0);
  for (std::size_t k = 1; k < diameters.size(); k += 2) diameters[k] = 1.4;
  Packing<D> p = random_packing<D>(diameters, 0.7, 5);
  p.positions[3][0] += 3.0 * p.box.side;  // unwrapped: written wrapped
  check_dump_frame<D, NoTangential>(p, 17);

  // Frictional: the springs' tangential forces are in the sum.
  p.mu = 0.5;
  System<D, NoTangential> probe(p);
  const auto contacts = probe.contacts(System<D, NoTangential>::coordinates_of(p));
  REQUIRE(contacts.size() >= 2);
  for (std::size_t c = 0; c < 2; ++c) {
    Vec<D> xi = Vec<D>::Zero();
    xi[0] = 0.01;
    xi -= xi.dot(contacts[c].normal) * contacts[c].normal;
    p.springs.push_back(SpringRecord<D>{contacts[c].i, contacts[c].j, xi});
  }
  check_dump_frame<D, SpringTangential>(p, 18);
}

TEMPLATE_TEST_CASE_SIG("a dump frame of a sheared box has LAMMPS's triclinic bounds", "[io]", ((int D), D), 2, 3) {
  for (const double shear : {0.25, -0.5}) {
    std::vector<double> diameters(24, 1.0);
    for (std::size_t k = 1; k < diameters.size(); k += 2) diameters[k] = 1.4;
    Packing<D> p = random_packing<D>(diameters, 0.7, 5);
    p.box.shear = shear;
    p.positions[3][1] += 2.0 * p.box.side;  // unwrapped: written wrapped into the tilted cell
    const double side = p.box.side, xy = shear * side;
    const std::string frame = lammps_dump_frame(p, 4);
    const auto lines = text_lines(frame);
    REQUIRE(lines.size() == 9 + static_cast<std::size_t>(p.size()));
    CHECK(lines[4] == "ITEM: BOX BOUNDS xy xz yz pp pp pp");
    // xlo_bound = xlo + min(0, xy), xhi_bound = xhi + max(0, xy); the tilts last.
    CHECK(lines[5] == fmt::format("{:.17g} {:.17g} {:.17g}", std::min(0.0, xy), side + std::max(0.0, xy), xy));
    CHECK(lines[6] == fmt::format("0 {:.17g} 0", side));
    CHECK(lines[7] == (D == 2 ? std::string("-0.5 0.5 0") : fmt::format("0 {:.17g} 0", side)));
    CHECK(lines[8] == "ITEM: ATOMS id type x y z radius fx fy fz");
    int mismatches = 0;
    for (int i = 0; i < p.size(); ++i) {
      const auto w = words_of(lines[static_cast<std::size_t>(9 + i)]);
      REQUIRE(w.size() == 9);
      const Vec<D> x = p.box.wrap(p.positions[static_cast<std::size_t>(i)]);
      for (int a = 0; a < D; ++a)
        if (!bits_equal(std::stod(w[static_cast<std::size_t>(2 + a)]), x[a])) ++mismatches;
      // Inside the tilted cell: 0 <= y < L and 0 <= x - shear y < L.
      if (!(x[1] >= 0.0 && x[1] < side && x[0] - shear * x[1] >= 0.0 && x[0] - shear * x[1] < side)) ++mismatches;
    }
    CHECK(mismatches == 0);

    FormatsTempDir dir;
    append_lammps_dump_frame(dir.path / "s.dump", p, 4);
    append_lammps_dump_frame(dir.path / "s.dump", p, 5);
    CHECK(scan_lammps_dump(dir.path / "s.dump", p.size()).steps == std::vector<long>{4, 5});
  }
}

TEST_CASE("dump frames append, and a scan counts the complete ones", "[io]") {
  FormatsTempDir dir;
  const fs::path dump = dir.path / "run.dump";
  Packing<2> p = random_packing<2>(default_diameters<2>(8), 0.6, 2);
  CHECK(scan_lammps_dump(dump, 8).steps.empty());  // no file yet
  append_lammps_dump_frame(dump, p, 0);
  scale_to_packing_fraction(p, 0.59);
  append_lammps_dump_frame(dump, p, 3);
  const std::string two = read_text(dump);
  CHECK(two == lammps_dump_frame(random_packing<2>(default_diameters<2>(8), 0.6, 2), 0) + lammps_dump_frame(p, 3));

  DumpScan scan = scan_lammps_dump(dump, 8);
  CHECK(scan.steps == std::vector<long>{0, 3});
  CHECK(scan.ends.back() == two.size());
  CHECK(scan_lammps_dump(dump, 9).steps.empty());  // another atom count: not this run's

  // A kill mid-append leaves a partial frame, not counted, and cut away.
  const std::string third = lammps_dump_frame(p, 4);
  for (const std::size_t cut : {std::size_t{5}, third.size() / 2, third.size() - 1}) {
    write_text(dump, two + third.substr(0, cut));
    scan = scan_lammps_dump(dump, 8);
    CHECK(scan.steps == std::vector<long>{0, 3});
    keep_lammps_dump_frames(dump, scan, 2);
    CHECK(read_text(dump) == two);
  }
  keep_lammps_dump_frames(dump, scan_lammps_dump(dump, 8), 1);
  CHECK(scan_lammps_dump(dump, 8).steps == std::vector<long>{0});
  keep_lammps_dump_frames(dump, scan_lammps_dump(dump, 8), 0);
  CHECK(read_text(dump).empty());
}
