// The extended-XYZ reader (io/xyz.hpp); the writer is xyz.cpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/io/xyz.hpp"
#include "text_fields.hpp"

namespace loosepack {

namespace {

using text::quote;

// Lattices whose diagonal entries agree to this (relative) are taken as square or cubic.
constexpr double xyz_extent_tolerance = 1e-12;

bool same_xyz_extent(double a, double b) {
  return std::abs(a - b) <= xyz_extent_tolerance * std::max(std::abs(a), std::abs(b));
}

class XyzReader {
 public:
  explicit XyzReader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(fmt::format("{}: {}", source_, message));
  }
  [[noreturn]] void fail(std::size_t line, const std::string& message) const {
    throw InputError(fmt::format("{}: line {}: {}", source_, line, message));
  }

 private:
  std::string source_;
};

struct XyzValue {
  std::string text;
  bool quoted = false;
};

// The key=value pairs of line 2, keys lowercased. A value is bare, "quoted" (a backslash
// escapes the next character) or {braced}; a key without a value is a flag, true.
std::map<std::string, XyzValue> xyz_comment_pairs(std::string_view line, const XyzReader& r) {
  std::map<std::string, XyzValue> out;
  std::size_t k = 0;
  const auto skip_space = [&] {
    while (k < line.size() && text::is_space(line[k])) ++k;
  };
  while (true) {
    skip_space();
    if (k >= line.size()) break;
    const std::size_t start = k;
    while (k < line.size() && line[k] != '=' && !text::is_space(line[k])) ++k;
    const std::string_view raw_key = line.substr(start, k - start);
    if (raw_key.empty()) r.fail(2, fmt::format("a value without a key at character {}", start + 1));
    const std::string key = text::lowercase(raw_key);
    skip_space();
    XyzValue value{"T", false};
    if (k < line.size() && line[k] == '=') {
      ++k;
      skip_space();
      value.text.clear();
      if (k < line.size() && (line[k] == '"' || line[k] == '{')) {
        const char close = line[k] == '"' ? '"' : '}';
        value.quoted = true;
        ++k;
        bool closed = false;
        while (k < line.size()) {
          const char c = line[k++];
          if (c == close) {
            closed = true;
            break;
          }
          if (c == '\\' && close == '"' && k < line.size())
            value.text += line[k++];
          else
            value.text += c;
        }
        if (!closed) r.fail(2, fmt::format("the value of {} has no closing {}", quote(raw_key), close));
      } else {
        const std::size_t from = k;
        while (k < line.size() && !text::is_space(line[k])) ++k;
        value.text = std::string(line.substr(from, k - from));
        if (value.text.empty()) r.fail(2, fmt::format("{} has an empty value", quote(raw_key)));
      }
    }
    if (out.count(key)) r.fail(2, fmt::format("key {} appears twice", quote(raw_key)));
    out.emplace(key, std::move(value));
  }
  return out;
}

std::optional<bool> xyz_logical(std::string_view s) {
  const std::string l = text::lowercase(s);
  if (l == "t" || l == "true" || l == "1") return true;
  if (l == "f" || l == "false" || l == "0") return false;
  return std::nullopt;
}

struct XyzColumn {
  std::string name;  // as written
  char type = 'R';   // S, R, I or L
  int width = 1;
  int first = 0;  // index of its first field on an atom line
};

std::vector<XyzColumn> xyz_properties(const std::string& spec, const XyzReader& r) {
  std::vector<std::string_view> parts;
  std::string_view rest = spec;
  while (true) {
    const auto colon = rest.find(':');
    parts.push_back(rest.substr(0, colon));
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
  if (parts.size() % 3 != 0)
    r.fail(2, fmt::format("Properties={} is not a list of name:type:count triples", quote(spec)));
  std::vector<XyzColumn> columns;
  int first = 0;
  for (std::size_t k = 0; k < parts.size(); k += 3) {
    XyzColumn c;
    c.name = std::string(parts[k]);
    if (c.name.empty()) r.fail(2, fmt::format("Properties={} has a column without a name", quote(spec)));
    const std::string type(parts[k + 1]);
    if (type.size() != 1 || std::string_view("SRILsril").find(type[0]) == std::string_view::npos)
      r.fail(2, fmt::format("column {} of Properties has type {}, expected S, R, I or L", quote(c.name),
                            quote(type)));
    c.type = static_cast<char>(type[0] >= 'a' ? type[0] - 'a' + 'A' : type[0]);
    const auto width = text::integer(parts[k + 2]);
    if (!width || *width < 1 || *width > 1000)
      r.fail(2, fmt::format("column {} of Properties has count {}, expected a whole number in [1, 1000]",
                            quote(c.name), quote(parts[k + 2])));
    c.width = static_cast<int>(*width);
    c.first = first;
    first += c.width;
    for (const XyzColumn& other : columns)
      if (text::lowercase(other.name) == text::lowercase(c.name))
        r.fail(2, fmt::format("column {} appears twice in Properties", quote(c.name)));
    columns.push_back(std::move(c));
  }
  return columns;
}

template <std::size_t K>
std::array<double, K> xyz_numbers(const std::string& name, const XyzValue& v, const XyzReader& r) {
  const auto f = text::fields(v.text);
  std::array<double, K> out{};
  if (f.size() != K)
    r.fail(2, fmt::format("{}=\"{}\" has {} entries, expected {}", name, v.text, f.size(), K));
  for (std::size_t k = 0; k < K; ++k) {
    const auto x = text::number(f[k]);
    if (!x || !std::isfinite(*x))
      r.fail(2, fmt::format("{}=\"{}\": entry {} is {}, expected a finite number", name, v.text, k + 1,
                            quote(f[k])));
    out[k] = *x;
  }
  return out;
}

}  // namespace

ImportedScene parse_extended_xyz(std::string_view text, const std::string& source, std::optional<int> dim) {
  const XyzReader r(source);
  if (dim && *dim != 2 && *dim != 3) r.fail(fmt::format("dimension {} asked, expected 2 or 3", *dim));
  const std::vector<std::string_view> lines = text::lines(text);
  if (lines.empty()) r.fail("empty file, expected an extended-XYZ file");
  const auto count_fields = text::fields(lines[0]);
  const auto count = count_fields.size() == 1 ? text::integer(count_fields[0]) : std::nullopt;
  if (!count || *count < 2 || *count > max_particles)
    r.fail(1, fmt::format("the atom count is {}, expected a whole number >= 2", quote(text::trim(lines[0]))));
  if (lines.size() < 2) r.fail("the file ends after line 1: no comment line with the Lattice");
  // An atom line takes at least 8 bytes (position and radius).
  if (static_cast<double>(*count) > static_cast<double>(text.size()) / 8.0)
    r.fail(1, fmt::format("{} atoms, more than a file of {} bytes can hold", *count, text.size()));
  const auto pairs = xyz_comment_pairs(lines[1], r);

  // The box.
  const auto lattice_it = pairs.find("lattice");
  if (lattice_it == pairs.end()) r.fail(2, "no Lattice=\"...\": loosepack needs the periodic box");
  const auto lattice = xyz_numbers<9>("Lattice", lattice_it->second, r);
  const std::string lattice_text = lattice_it->second.text;
  const double side = lattice[0];
  const auto refuse_lattice = [&](const std::string& why) {
    r.fail(2, fmt::format("Lattice=\"{}\" {}: loosepack needs a square (2D) or cubic (3D) box", lattice_text,
                          why));
  };
  if (!(side > 0.0)) refuse_lattice("has a first entry <= 0");
  // The rows are the lattice vectors; the second may lean along x: a Lees-Edwards shear.
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col)
      if (row != col && !(row == 1 && col == 0) &&
          std::abs(lattice[static_cast<std::size_t>(3 * row + col)]) > xyz_extent_tolerance * side)
        refuse_lattice("is not diagonal but for the tilt of the second vector along x (entry 4)");
  if (!same_xyz_extent(lattice[4], side)) refuse_lattice("is not square");
  const double xy = lattice[3];
  if (!(std::abs(xy) <= 0.5 * side))
    r.fail(2, fmt::format("Lattice=\"{}\": the second vector's x component (the tilt xy) is {}, expected "
                          "|xy| <= L / 2 = {} (a shear of at most 1/2)",
                          lattice_text, xy, 0.5 * side));
  double shear = shear_of_tilt(xy, side);
  if (const auto it = pairs.find("shear"); it != pairs.end()) {
    const auto s = text::number(it->second.text);
    if (!s || !std::isfinite(*s) || !(std::abs(*s) <= 0.5))
      r.fail(2, fmt::format("shear={} is not a finite number in [-0.5, 0.5]", quote(it->second.text)));
    if (std::abs(*s * side - xy) > xyz_extent_tolerance * side)
      r.fail(2, fmt::format("shear={} disagrees with Lattice=\"{}\", whose tilt xy = {} is a shear of {}",
                            it->second.text, lattice_text, xy, xy / side));
    shear = *s;
  }
  std::array<bool, 3> pbc = {true, true, true};
  bool pbc_given = false;
  if (const auto it = pairs.find("pbc"); it != pairs.end()) {
    const auto f = text::fields(it->second.text);
    if (f.size() != 3)
      r.fail(2, fmt::format("pbc=\"{}\" has {} entries, expected 3 (T or F)", it->second.text, f.size()));
    for (std::size_t k = 0; k < 3; ++k) {
      const auto b = xyz_logical(f[k]);
      if (!b)
        r.fail(2, fmt::format("pbc=\"{}\": entry {} is {}, expected T or F", it->second.text, k + 1,
                              quote(f[k])));
      pbc[k] = *b;
    }
    if (!pbc[0] || !pbc[1])
      r.fail(2, fmt::format("pbc=\"{}\": loosepack's box is periodic in x and y", it->second.text));
    pbc_given = true;
  }
  std::array<double, 3> origin{};
  if (const auto it = pairs.find("origin"); it != pairs.end())
    origin = xyz_numbers<3>("Origin", it->second, r);

  // The columns.
  const auto properties_it = pairs.find("properties");
  const std::string spec = properties_it == pairs.end() ? "species:S:1:pos:R:3" : properties_it->second.text;
  const std::vector<XyzColumn> columns = xyz_properties(spec, r);
  const XyzColumn* pos = nullptr;
  const XyzColumn* size = nullptr;
  double size_factor = 1.0;  // diameter = factor x column
  for (const XyzColumn& c : columns) {
    const std::string name = text::lowercase(c.name);
    if (name == "pos") {
      pos = &c;
    } else if (name == "radius" || name == "radii" || name == "diameter") {
      if (size)
        r.fail(2, fmt::format("Properties has both {} and {}: one size column expected", quote(size->name),
                              quote(c.name)));
      size = &c;
      size_factor = name == "diameter" ? 1.0 : 2.0;
    }
  }
  if (!pos) r.fail(2, fmt::format("Properties={} has no pos column", quote(spec)));
  if (pos->type != 'R' || pos->width != 3)
    r.fail(2, fmt::format("column pos is {}:{}, expected R:3", pos->type, pos->width));
  if (!size)
    r.fail(2, fmt::format("Properties={} has no radius column (radius, radii or diameter): "
                          "loosepack needs the particle sizes",
                          quote(spec)));
  if (size->type != 'R' || size->width != 1)
    r.fail(2, fmt::format("column {} is {}:{}, expected R:1", quote(size->name), size->type, size->width));
  const std::size_t width = static_cast<std::size_t>(columns.back().first + columns.back().width);

  // The atoms.
  const auto n = static_cast<std::size_t>(*count);
  ImportedScene scene;
  scene.diameters.resize(n);
  scene.positions.resize(n);
  constexpr std::array<const char*, 3> axis_names = {"x", "y", "z"};
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = i + 3;
    if (at > lines.size())
      r.fail(fmt::format("the file ends after {} of the {} atoms of line 1 (truncated?)", i, n));
    const auto f = text::fields(lines[at - 1]);
    if (f.size() != width)
      r.fail(at, fmt::format("{} fields, but Properties={} declares {} (atom {} of {})", f.size(),
                             quote(spec), width, i + 1, n));
    for (const XyzColumn& c : columns) {
      for (int w = 0; w < c.width; ++w) {
        const std::string_view field = f[static_cast<std::size_t>(c.first + w)];
        bool ok = true;
        if (c.type == 'R')
          ok = text::number(field).has_value();
        else if (c.type == 'I')
          ok = text::integer(field).has_value();
        else if (c.type == 'L')
          ok = xyz_logical(field).has_value();
        if (!ok)
          r.fail(at,
                 fmt::format("column {} of atom {} is {}, expected {}", quote(c.name), i + 1, quote(field),
                             c.type == 'R'   ? "a number"
                             : c.type == 'I' ? "a whole number"
                                             : "T or F"));
      }
    }
    for (std::size_t a = 0; a < 3; ++a) {
      const std::string_view field = f[static_cast<std::size_t>(pos->first) + a];
      const double x = *text::number(field);
      if (!std::isfinite(x))
        r.fail(at, fmt::format("{} of atom {} is {}, expected a finite number", axis_names[a], i + 1,
                               quote(field)));
      scene.positions[i][a] = x - origin[a];
      if (std::abs(scene.positions[i][a]) > 1e6 * side)
        r.fail(at, fmt::format("{} of atom {} is {}, more than 1e6 box sides from the box", axis_names[a],
                               i + 1, quote(field)));
    }
    const std::string_view field = f[static_cast<std::size_t>(size->first)];
    const double s = *text::number(field);
    if (!std::isfinite(s) || !(s > 0.0))
      r.fail(at, fmt::format("{} of atom {} is {}, expected a finite number > 0", size->name, i + 1,
                             quote(field)));
    scene.diameters[i] = size_factor * s;
    if (!std::isfinite(scene.diameters[i]))
      r.fail(at, fmt::format("{} of atom {} is {}: its diameter is beyond the doubles", size->name, i + 1,
                             quote(field)));
  }
  for (std::size_t k = n + 2; k < lines.size(); ++k)
    if (!text::trim(lines[k]).empty())
      r.fail(k + 1, fmt::format("more lines than the {} atoms of line 1 (loosepack reads one frame, not "
                                "a trajectory): {}",
                                n, quote(text::trim(lines[k]))));

  // The dimension.
  const bool flat =
      std::all_of(scene.positions.begin(), scene.positions.end(), [](const auto& x) { return x[2] == 0.0; });
  if (dim)
    scene.dim = *dim;
  else if (pbc_given && !pbc[2])
    scene.dim = 2;
  else
    scene.dim = flat && !same_xyz_extent(lattice[8], side) ? 2 : 3;
  if (scene.dim == 3) {
    if (!same_xyz_extent(lattice[8], side)) refuse_lattice("is not cubic");
    if (!pbc[2]) r.fail(2, "pbc says the box is not periodic in z, but a 3D state is");
  } else {
    for (std::size_t i = 0; i < n; ++i)
      if (scene.positions[i][2] != 0.0)
        r.fail(i + 3, fmt::format("z of atom {} is {}, but a 2D state has z = 0", i + 1,
                                  scene.positions[i][2] + origin[2]));
  }
  scene.side = side;
  scene.shear = shear;
  return scene;
}

ImportedScene read_extended_xyz(const std::filesystem::path& path, std::optional<int> dim) {
  return parse_extended_xyz(text::read_file(path, "an extended-XYZ file"), path.string(), dim);
}

}  // namespace loosepack
