#include "loosepack/io/state_json.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <cstdint>
#include <limits>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/memory_limit.hpp"
#include "loosepack/io/atomic_file.hpp"

namespace loosepack {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------
// Atomic file writes

namespace {

// Errors that come from the path the user gave rather than from the machine.
bool is_path_errno(int e) {
  switch (e) {
    case EACCES: case EPERM: case EROFS: case ENOENT: case ENOTDIR: case EISDIR:
    case ENAMETOOLONG: case ELOOP: case EEXIST:
      return true;
    default:
      return false;
  }
}

[[noreturn]] void throw_errno(int e, const std::string& what) {
  const std::string message = fmt::format("{} ({})", what, std::strerror(e));
  if (is_path_errno(e)) throw InputError(message);
  throw RunError(message);
}

std::string folder_problem(int e, const fs::path& folder) {
  switch (e) {
    case EACCES: case EPERM: case EROFS:
      return fmt::format("folder '{}' is not writable", folder.string());
    case ENOENT:
      return fmt::format("folder '{}' does not exist", folder.string());
    case ENOTDIR:
      return fmt::format("'{}' is not a folder", folder.string());
    default:
      return fmt::format("cannot create a file in folder '{}'", folder.string());
  }
}

}  // namespace

void remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto at = name.rfind(".tmp-");
    if (name.empty() || name[0] != '.' || at == std::string::npos) continue;
    const long pid = std::atol(name.c_str() + at + 5);
    if (pid > 0 && pid != static_cast<long>(::getpid()) && ::kill(static_cast<pid_t>(pid), 0) != 0 &&
        errno == ESRCH)
      fs::remove(entry.path(), ec);
  }
}

void write_file_atomically(const fs::path& target, std::string_view content) {
  const fs::path name = target.filename();
  if (name.empty() || name == "." || name == "..")
    throw InputError(fmt::format("cannot write '{}': not a file name", target.string()));
  // Same folder as the target, so that rename() replaces it in one step.
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  static std::atomic<unsigned long> counter{0};

  fs::path temp;
  int fd = -1;
  for (int attempt = 0; attempt < 64; ++attempt) {
    temp = folder / fmt::format(".{}.tmp-{}-{}", name.string(), static_cast<long>(::getpid()),
                                counter.fetch_add(1));
    // Mode 0666 lets the umask decide the final permissions, as for a plain open().
    fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0 || errno != EEXIST) break;
  }
  if (fd < 0) {
    const int e = errno;
    throw_errno(e, fmt::format("cannot write '{}': {}", target.string(), folder_problem(e, folder)));
  }

  const auto give_up = [&](int e, const char* step) {
    if (fd >= 0) ::close(fd);
    ::unlink(temp.c_str());
    throw_errno(e, fmt::format("cannot write '{}': {} failed", target.string(), step));
  };
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      give_up(errno, "write");
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) give_up(errno, "fsync");
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) give_up(errno, "close");
  if (::rename(temp.c_str(), target.c_str()) != 0) {
    const int e = errno;
    if (e == EISDIR) {
      ::unlink(temp.c_str());
      throw InputError(fmt::format("cannot write '{}': it is a folder", target.string()));
    }
    give_up(e, "rename");
  }
  // Make the rename itself durable; a failure here leaves a complete file, so it is ignored.
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

// ---------------------------------------------------------------------------------------
// Writing states

namespace {

constexpr std::array<const char*, 12> top_level_fields = {
    "format", "dim", "box", "shear", "mu", "kn", "kt", "phi", "pressure", "diameters",
    "positions", "contacts"};
constexpr std::array<const char*, 6> contact_fields = {"i", "j", "spring", "fn", "ft",
                                                       "sliding"};

template <std::size_t K>
std::string join(const std::array<const char*, K>& names) {
  std::string out;
  for (const char* n : names) out += out.empty() ? n : fmt::format(", {}", n);
  return out;
}

template <std::size_t K>
bool contains(const std::array<const char*, K>& names, const std::string& key) {
  for (const char* n : names)
    if (key == n) return true;
  return false;
}

std::string count(std::size_t n, const char* one, const char* many) {
  return fmt::format("{} {}", n, n == 1 ? one : many);
}

std::string dump(const json& v) { return v.dump(-1, ' ', false, json::error_handler_t::replace); }

// An object on one line with the listed keys first, in that order.
template <std::size_t K>
std::string dump_ordered(const json& obj, const std::array<const char*, K>& order) {
  std::string out = "{";
  const auto put = [&](const std::string& key, const json& value) {
    if (out.size() > 1) out += ", ";
    out += dump(json(key)) + ": " + dump(value);
  };
  for (const char* key : order)
    if (auto it = obj.find(key); it != obj.end()) put(key, *it);
  for (const auto& [key, value] : obj.items())
    if (!contains(order, key)) put(key, value);
  return out + "}";
}

// One entry per line: a 16384-particle state stays readable and diffable.
std::string dump_lines(const json& array, bool contact_objects) {
  if (!array.is_array() || array.empty()) return dump(array);
  std::string out = "[\n";
  bool first = true;
  for (const auto& entry : array) {
    if (!first) out += ",\n";
    first = false;
    out += "  ";
    out += contact_objects && entry.is_object() ? dump_ordered(entry, contact_fields) : dump(entry);
  }
  return out + "\n]";
}

void require_finite_for_output(double x, const std::string& name) {
  if (!std::isfinite(x))
    throw RunError(fmt::format("cannot write state: {} is {}, not a finite number", name, x));
}

template <int D>
json vector_json(const Vec<D>& v, const std::string& name) {
  json out = json::array();
  for (int k = 0; k < D; ++k) {
    require_finite_for_output(v[k], fmt::format("{}[{}]", name, k));
    out.push_back(v[k]);
  }
  return out;
}

}  // namespace

template <int D>
json state_to_json(const Packing<D>& p, double pressure,
                   const std::vector<ContactReport<D>>& contacts) {
  const int n = p.size();
  if (p.positions.size() != p.diameters.size())
    throw RunError(fmt::format("cannot write state: {} positions for {} diameters",
                               p.positions.size(), p.diameters.size()));
  if (!(p.box.side > 0.0) || !std::isfinite(p.box.side))
    throw RunError(fmt::format("cannot write state: box side is {}", p.box.side));
  if (!(std::abs(p.box.shear) <= 0.5))
    throw RunError(fmt::format("cannot write state: box shear is {}, outside [-0.5, 0.5]", p.box.shear));
  require_finite_for_output(p.mu, "mu");
  require_finite_for_output(p.kn, "kn");
  require_finite_for_output(p.kt, "kt");
  require_finite_for_output(pressure, "pressure");
  const double phi = packing_fraction(p);
  require_finite_for_output(phi, "phi");

  json state = json::object();
  state["format"] = state_format;
  state["dim"] = D;
  state["box"] = json::array();
  for (int k = 0; k < D; ++k) state["box"].push_back(p.box.side);
  // Only a sheared box has the key, so that an unsheared state's file keeps its bytes.
  if (p.box.sheared()) state["shear"] = p.box.shear;
  state["mu"] = p.mu;
  state["kn"] = p.kn;
  state["kt"] = p.kt;
  state["phi"] = phi;
  state["pressure"] = pressure;

  json diameters = json::array();
  for (int i = 0; i < n; ++i) {
    const double d = p.diameters[static_cast<std::size_t>(i)];
    require_finite_for_output(d, fmt::format("diameters[{}]", i));
    diameters.push_back(d);
  }
  json positions = json::array();
  for (int i = 0; i < n; ++i)
    positions.push_back(vector_json<D>(p.box.wrap(p.positions[static_cast<std::size_t>(i)]),
                                       fmt::format("positions[{}]", i)));
  state["diameters"] = std::move(diameters);
  state["positions"] = std::move(positions);

  json list = json::array();
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const ContactReport<D>& c = contacts[k];
    if (c.i < 0 || c.j >= n || c.i >= c.j)
      throw RunError(fmt::format("cannot write state: contact {} has i = {}, j = {} (need 0 <= i < j < {})",
                                 k, c.i, c.j, n));
    const std::string name = fmt::format("contacts[{}]", k);
    require_finite_for_output(c.fn, name + ".fn");
    json entry = json::object();
    entry["i"] = c.i;
    entry["j"] = c.j;
    entry["spring"] = vector_json<D>(c.spring, name + ".spring");
    entry["fn"] = c.fn;
    entry["ft"] = vector_json<D>(c.ft, name + ".ft");
    entry["sliding"] = c.sliding;
    list.push_back(std::move(entry));
  }
  state["contacts"] = std::move(list);
  return state;
}

std::string format_state(const json& state) {
  if (!state.is_object()) return dump(state) + "\n";
  std::string out = "{\n";
  bool first = true;
  const auto put = [&](const std::string& key, const json& value) {
    if (!first) out += ",\n";
    first = false;
    out += dump(json(key)) + ": ";
    if (key == "positions" || key == "contacts") out += dump_lines(value, key == "contacts");
    else out += dump(value);
  };
  for (const char* key : top_level_fields)
    if (auto it = state.find(key); it != state.end()) put(key, *it);
  for (const auto& [key, value] : state.items())
    if (!contains(top_level_fields, key)) put(key, value);
  return out + "\n}\n";
}

template <int D>
void write_state(const fs::path& path, const Packing<D>& p, double pressure,
                 const std::vector<ContactReport<D>>& contacts) {
  write_file_atomically(path, format_state(state_to_json(p, pressure, contacts)));
}

// ---------------------------------------------------------------------------------------
// Reading JSON files

json read_json_file(const fs::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found)
    throw InputError(fmt::format("{}: no such file", name));
  if (status.type() == fs::file_type::directory)
    throw InputError(fmt::format("{}: is a folder, expected a JSON file", name));
  if (const auto size = fs::file_size(path, ec); !ec)
    require_memory(json_parse_bytes(static_cast<double>(size)), fmt::format("reading {}", name),
                   fmt::format("{} of JSON text", format_bytes(static_cast<double>(size))));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open for reading ({})", name, std::strerror(errno)));
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputError(fmt::format("{}: read error", name));

  // nlohmann keeps the last of repeated keys silently; a repeated key is refused instead.
  std::vector<std::set<std::string>> open_objects;
  const json::parser_callback_t refuse_duplicates = [&](int, json::parse_event_t event,
                                                        json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: open_objects.emplace_back(); break;
      case json::parse_event_t::object_end: open_objects.pop_back(); break;
      case json::parse_event_t::key:
        if (!open_objects.back().insert(parsed.get<std::string>()).second)
          throw InputError(fmt::format("{}: key {} appears twice in one object", name, dump(parsed)));
        break;
      default: break;
    }
    return true;
  };
  try {
    return json::parse(text, refuse_duplicates);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    if (const auto cut = what.find("] "); what.starts_with("[json.exception") && cut != std::string::npos)
      what = what.substr(cut + 2);
    throw InputError(fmt::format("{}: not valid JSON (byte {}): {}", name, e.byte, what));
  } catch (const json::exception& e) {
    std::string what = e.what();  // e.g. a number overflow, 1e999
    if (const auto cut = what.find("] "); what.starts_with("[json.exception") && cut != std::string::npos)
      what = what.substr(cut + 2);
    throw InputError(fmt::format("{}: not valid JSON: {}", name, what));
  }
}

// ---------------------------------------------------------------------------------------
// Reading states

namespace {

enum class Range { Any, NonNegative, Positive };

// A JSON value as it reads in an error message.
std::string describe(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return dump(v) + " (a boolean)";
    case json::value_t::string: {
      std::string s = dump(v);
      if (s.size() > 60) s = s.substr(0, 56) + "...\"";
      return s + " (a string)";
    }
    case json::value_t::number_float: return fmt::format("{}", v.get<double>());
    case json::value_t::array: {
      const std::string s = dump(v);
      return s.size() <= 60 ? s : fmt::format("an array of {} entries", v.size());
    }
    case json::value_t::object: return "an object";
    default: return dump(v);
  }
}

// Validation with messages "<source>: <field> is <value>, expected <what>".
class Checker {
 public:
  explicit Checker(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(fmt::format("{}: {}", source_, message));
  }

  [[noreturn]] void bad(const json& v, const std::string& name, const std::string& expected) const {
    if (v.is_null()) fail(fmt::format("{} is null, expected {}", name, expected));
    fail(fmt::format("{} is {}, expected {}", name, describe(v), expected));
  }

  const json& required(const json& obj, const char* key, const std::string& owner = {}) const {
    const auto it = obj.find(key);
    if (it == obj.end()) {
      if (owner.empty()) fail(fmt::format("missing field \"{}\"", key));
      fail(fmt::format("{} is missing field \"{}\"", owner, key));
    }
    return *it;
  }

  double number(const json& v, const std::string& name, Range range = Range::Any) const {
    const char* expected = range == Range::Positive      ? "a finite number > 0"
                           : range == Range::NonNegative ? "a finite number >= 0"
                                                         : "a finite number";
    if (!v.is_number()) bad(v, name, expected);
    const double x = v.get<double>();  // a literal like 1e999 parses to inf
    if (!std::isfinite(x) || (range == Range::Positive && !(x > 0.0)) ||
        (range == Range::NonNegative && !(x >= 0.0)))
      bad(v, name, expected);
    return x;
  }

  long integer(const json& v, const std::string& name, long lo, long hi,
               const std::string& expected) const {
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u <= static_cast<std::uint64_t>(LONG_MAX) && static_cast<long>(u) >= lo &&
          static_cast<long>(u) <= hi)
        return static_cast<long>(u);
    } else if (v.is_number_integer()) {
      const auto s = v.get<std::int64_t>();
      if (s >= lo && s <= hi) return static_cast<long>(s);
    } else if (v.is_number_float()) {
      // Some writers print every number as a double; 3.0 is still the integer 3.
      const double x = v.get<double>();
      if (std::isfinite(x) && x == std::floor(x) && x >= static_cast<double>(lo) &&
          x <= static_cast<double>(hi))
        return static_cast<long>(x);
    }
    bad(v, name, expected);
  }

  template <int D>
  Vec<D> vector(const json& v, const std::string& name) const {
    if (!v.is_array()) bad(v, name, fmt::format("an array of {} numbers", D));
    if (v.size() != static_cast<std::size_t>(D))
      fail(fmt::format("{} has {}, expected {} (dim is {})", name,
                       count(v.size(), "component", "components"), D, D));
    Vec<D> out;
    for (int k = 0; k < D; ++k)
      out[k] = number(v[static_cast<std::size_t>(k)], fmt::format("{}[{}]", name, k));
    return out;
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

// Object, known fields only, format and dim: enough to choose D.
int check_header(const json& state, const Checker& c) {
  if (!state.is_object()) c.bad(state, "the top level", "a JSON object");
  for (const auto& [key, value] : state.items())
    if (!contains(top_level_fields, key))
      c.fail(fmt::format("unknown field \"{}\" (known fields: {})", key, join(top_level_fields)));
  const json& format = c.required(state, "format");
  if (!format.is_string() || format.get<std::string>() != state_format)
    c.bad(format, "format", fmt::format("\"{}\"", state_format));
  return static_cast<int>(c.integer(c.required(state, "dim"), "dim", 2, 3, "2 or 3"));
}

template <int D>
void read_contacts(const json& list, Packing<D>& p, const Checker& c) {
  if (!list.is_array()) c.bad(list, "contacts", "an array of contact objects");
  const int n = p.size();
  const std::string index_range = fmt::format("an integer particle index in [0, {}]", n - 1);
  std::map<std::pair<long, long>, std::size_t> seen;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const json& entry = list[k];
    const std::string name = fmt::format("contacts[{}]", k);
    if (!entry.is_object()) c.bad(entry, name, "an object with fields i, j");
    for (const auto& [key, value] : entry.items())
      if (!contains(contact_fields, key))
        c.fail(fmt::format("{} has unknown field \"{}\" (known fields: {})", name, key,
                           join(contact_fields)));
    const long i = c.integer(c.required(entry, "i", name), name + ".i", 0, n - 1, index_range);
    const long j = c.integer(c.required(entry, "j", name), name + ".j", 0, n - 1, index_range);
    if (i == j) c.fail(fmt::format("{} has i = j = {}: a particle cannot touch itself", name, i));
    if (i > j) c.fail(fmt::format("{} has i = {} > j = {}, expected i < j", name, i, j));
    if (const auto [it, fresh] = seen.emplace(std::pair{i, j}, k); !fresh)
      c.fail(fmt::format("{} (i = {}, j = {}) repeats contacts[{}]", name, i, j, it->second));

    Vec<D> spring = Vec<D>::Zero();
    if (const auto it = entry.find("spring"); it != entry.end())
      spring = c.vector<D>(*it, name + ".spring");
    // Recomputed from the positions, so only their type is checked.
    if (const auto it = entry.find("fn"); it != entry.end()) c.number(*it, name + ".fn");
    if (const auto it = entry.find("ft"); it != entry.end()) c.vector<D>(*it, name + ".ft");
    if (const auto it = entry.find("sliding"); it != entry.end() && !it->is_boolean())
      c.bad(*it, name + ".sliding", "true or false");

    const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
    const double distance = p.box.minimum_image(p.positions[ui] - p.positions[uj]).norm();
    const double reach = 0.5 * (p.diameters[ui] + p.diameters[uj]);
    // The writer found the pair touching from unwrapped coordinates; wrapped into the box,
    // its distance can come out a few ulps of L longer. Within that it still touches.
    const double rounding = 8.0 * std::numeric_limits<double>::epsilon() * std::max(p.box.side, reach);
    if (distance >= reach + rounding)
      c.fail(fmt::format("{} lists particles {} and {}, which do not overlap: gap {} "
                         "(distance {} >= (d_i + d_j)/2 = {})",
                         name, i, j, distance - reach, distance, reach));
    // Springs have no meaning without friction.
    if (p.frictional())
      p.springs.push_back(SpringRecord<D>{static_cast<int>(i), static_cast<int>(j), spring});
  }
}

template <int D>
Packing<D> parse_state(const json& state, const Checker& c) {
  const int dim = check_header(state, c);
  if (dim != D) c.fail(fmt::format("dim is {}, but a {}D state was expected", dim, D));

  Packing<D> p;
  const json& box = c.required(state, "box");
  if (!box.is_array()) c.bad(box, "box", fmt::format("an array of {} positive numbers", D));
  if (box.size() != static_cast<std::size_t>(D))
    c.fail(fmt::format("box has {}, expected {} (dim is {})",
                       count(box.size(), "entry", "entries"), D, D));
  for (int k = 0; k < D; ++k) {
    const double side = c.number(box[static_cast<std::size_t>(k)], fmt::format("box[{}]", k), Range::Positive);
    if (k == 0) p.box.side = side;
    else if (side != p.box.side)
      c.fail(fmt::format("box is {}, expected {} equal sides: the box must be {}", dump(box), D,
                         D == 2 ? "square" : "cubic"));
  }
  // Lees-Edwards: the images across the y faces are displaced along x by shear * L.
  if (const auto it = state.find("shear"); it != state.end()) {
    const char* expected = "a finite number in [-0.5, 0.5] (the tilt xy over L)";
    if (!it->is_number()) c.bad(*it, "shear", expected);
    p.box.shear = it->get<double>();
    if (!(std::abs(p.box.shear) <= 0.5)) c.bad(*it, "shear", expected);  // NaN and inf too
  }

  p.mu = c.number(c.required(state, "mu"), "mu", Range::NonNegative);
  if (const auto it = state.find("kn"); it != state.end()) p.kn = c.number(*it, "kn", Range::Positive);
  if (const auto it = state.find("kt"); it != state.end()) p.kt = c.number(*it, "kt", Range::NonNegative);
  // Recomputed from the packing, never trusted; only their type is checked.
  if (const auto it = state.find("phi"); it != state.end()) c.number(*it, "phi");
  if (const auto it = state.find("pressure"); it != state.end()) c.number(*it, "pressure");

  const json& diameters = c.required(state, "diameters");
  if (!diameters.is_array()) c.bad(diameters, "diameters", "an array of positive numbers");
  if (diameters.size() < 2)
    c.fail(fmt::format("diameters has {}, expected at least 2 particles",
                       count(diameters.size(), "entry", "entries")));
  p.diameters.reserve(diameters.size());
  for (std::size_t i = 0; i < diameters.size(); ++i)
    p.diameters.push_back(c.number(diameters[i], fmt::format("diameters[{}]", i), Range::Positive));
  if (diameters.size() > static_cast<std::size_t>(INT_MAX)) c.fail("diameters: too many particles");

  const json& positions = c.required(state, "positions");
  if (!positions.is_array()) c.bad(positions, "positions", fmt::format("an array of arrays of {} numbers", D));
  if (positions.size() != diameters.size())
    c.fail(fmt::format("positions has {} but diameters has {}",
                       count(positions.size(), "entry", "entries"), diameters.size()));
  p.positions.reserve(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const std::string name = fmt::format("positions[{}]", i);
    const Vec<D> x = c.vector<D>(positions[i], name);
    // Folding back from millions of boxes away would keep few significant bits.
    for (int k = 0; k < D; ++k)
      if (std::abs(x[k]) > 1e6 * p.box.side)
        c.fail(fmt::format("{}[{}] is {}, more than 1e6 box sides (L = {}) from the box", name,
                           k, x[k], p.box.side));
    p.positions.push_back(p.box.wrap(x));
  }

  if (const auto it = state.find("contacts"); it != state.end()) read_contacts(*it, p, c);
  return p;
}

}  // namespace

int read_state_dimension(const json& state, const std::string& source) {
  const Checker c(source);
  try {
    return check_header(state, c);
  } catch (const json::exception& e) {
    c.fail(fmt::format("malformed state ({})", e.what()));
  }
}

template <int D>
Packing<D> state_from_json(const json& state, const std::string& source) {
  const Checker c(source);
  try {
    return parse_state<D>(state, c);
  } catch (const json::exception& e) {
    c.fail(fmt::format("malformed state ({})", e.what()));
  }
}

template <int D>
Packing<D> read_state(const fs::path& path) {
  return state_from_json<D>(read_json_file(path), path.string());
}

#define LOOSEPACK_INSTANTIATE(D)                                                              \
  template struct ContactReport<D>;                                                           \
  template json state_to_json<D>(const Packing<D>&, double, const std::vector<ContactReport<D>>&); \
  template void write_state<D>(const fs::path&, const Packing<D>&, double,                     \
                               const std::vector<ContactReport<D>>&);                          \
  template Packing<D> state_from_json<D>(const json&, const std::string&);                    \
  template Packing<D> read_state<D>(const fs::path&);
LOOSEPACK_INSTANTIATE(2)
LOOSEPACK_INSTANTIATE(3)
#undef LOOSEPACK_INSTANTIATE

}  // namespace loosepack
