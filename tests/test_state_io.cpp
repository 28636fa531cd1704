#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "loosepack/core/errors.hpp"
#include "loosepack/core/packing.hpp"
#include "loosepack/io/atomic_file.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/io/xyz.hpp"

using namespace loosepack;
using nlohmann::json;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// A fresh folder per test case, removed at the end.
struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("loosepack_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

template <int D>
bool same_bits(const Vec<D>& a, const Vec<D>& b) {
  for (int k = 0; k < D; ++k)
    if (!same_bits(a[k], b[k])) return false;
  return true;
}

// Overlapping pairs i < j by brute force, for building contact lists.
template <int D>
std::vector<std::pair<int, int>> overlapping_pairs(const Packing<D>& p) {
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < p.size(); ++i)
    for (int j = i + 1; j < p.size(); ++j) {
      const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
      const double r = p.box.minimum_image(p.positions[ui] - p.positions[uj]).norm();
      if (r < 0.5 * (p.diameters[ui] + p.diameters[uj])) pairs.emplace_back(i, j);
    }
  return pairs;
}

// A frictional packing with awkward doubles and springs on a few of its contacts; with a
// shear, its box is sheared and the positions wrapped into it.
template <int D>
std::pair<Packing<D>, std::vector<ContactReport<D>>> frictional_scene(std::uint64_t seed, double shear = 0.0) {
  auto p = random_packing<D>(default_diameters<D>(64), 0.9, seed);
  p.mu = 0.3;
  p.kn = 1.0;
  p.kt = 0.7000000000000001;
  p.diameters[5] = 1.0 + 0x1p-52;  // one ulp above 1: a distinct diameter
  p.positions[0][0] = std::nextafter(p.box.side, 0.0);  // largest value below L
  p.positions[1][D - 1] = 0.0;
  p.positions[2][0] = 0.1 + 0.2;
  if (shear != 0.0) {
    p.box.shear = shear;
    for (auto& x : p.positions) x = p.box.wrap(x);
  }
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> gauss;
  std::vector<ContactReport<D>> contacts;
  for (const auto& [i, j] : overlapping_pairs(p)) {
    ContactReport<D> c;
    c.i = i;
    c.j = j;
    if (contacts.size() % 2 == 0)
      for (int k = 0; k < D; ++k) c.spring[k] = 1e-3 * gauss(engine);
    c.fn = std::abs(gauss(engine));
    for (int k = 0; k < D; ++k) c.ft[k] = gauss(engine);
    c.sliding = contacts.size() % 3 == 0;
    contacts.push_back(c);
  }
  REQUIRE(contacts.size() >= 4);
  contacts[0].spring[0] = 4.9406564584124654e-324;  // smallest denormal
  contacts[1].spring[D - 1] = -0.0;
  p.springs.clear();
  for (const auto& c : contacts) p.springs.push_back(SpringRecord<D>{c.i, c.j, c.spring});
  return {p, contacts};
}

// A small valid 3D state that each malformed case changes in one place.
json base_state() {
  return json::parse(R"({
    "format": "loosepack-state/1", "dim": 3, "box": [4.0, 4.0, 4.0], "mu": 0.5, "kn": 1.0,
    "kt": 1.0, "phi": 0.1, "pressure": 0.01, "diameters": [1.0, 1.0, 1.4, 1.0],
    "positions": [[0.5, 0.5, 0.5], [1.4, 0.5, 0.5], [3.0, 3.0, 3.0], [0.5, 2.5, 0.5]],
    "contacts": [{"i": 0, "j": 1, "spring": [0.0, 0.01, 0.0], "fn": 0.1, "ft": [0, 0, 0], "sliding": false}]
  })");
}

// The message of the InputError that reading the state throws; fails if none is thrown.
template <int D>
std::string input_error(const json& state) {
  try {
    state_from_json<D>(state);
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL("no InputError for " << state.dump());
  return {};
}

std::string input_error_from_file(const fs::path& path) {
  try {
    read_json_file(path);
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL("no InputError for " << path);
  return {};
}

std::vector<std::string> split_words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("a written state reads back bit-identical", "[io]", ((int D), D), 2, 3) {
  TempDir dir;
  const auto [p, contacts] = frictional_scene<D>(7 + D);
  const double pressure = 1.2345678901234567e-5;
  const fs::path file = dir.path / "state.json";
  write_state(file, p, pressure, contacts);

  const json j = read_json_file(file);
  CHECK(j.at("format") == "loosepack-state/1");
  CHECK(j.at("dim") == D);
  CHECK(same_bits(j.at("phi").get<double>(), packing_fraction(p)));
  CHECK(same_bits(j.at("pressure").get<double>(), pressure));
  CHECK(read_state_dimension(j) == D);

  const Packing<D> q = state_from_json<D>(j);
  CHECK(same_bits(q.box.side, p.box.side));
  CHECK(same_bits(q.mu, p.mu));
  CHECK(same_bits(q.kn, p.kn));
  CHECK(same_bits(q.kt, p.kt));
  REQUIRE(q.size() == p.size());
  for (std::size_t i = 0; i < p.diameters.size(); ++i) {
    CHECK(same_bits(q.diameters[i], p.diameters[i]));
    CHECK(same_bits<D>(q.positions[i], p.positions[i]));
  }
  REQUIRE(q.springs.size() == p.springs.size());
  for (std::size_t k = 0; k < p.springs.size(); ++k) {
    CHECK(q.springs[k].i == p.springs[k].i);
    CHECK(q.springs[k].j == p.springs[k].j);
    CHECK(same_bits<D>(q.springs[k].spring, p.springs[k].spring));
  }
  CHECK(std::signbit(q.springs[1].spring[D - 1]));

  // Reported contact quantities are written as given.
  const json& c0 = j.at("contacts").at(0);
  CHECK(same_bits(c0.at("fn").get<double>(), contacts[0].fn));
  CHECK(same_bits(c0.at("ft").at(0).get<double>(), contacts[0].ft[0]));
  CHECK(c0.at("sliding") == contacts[0].sliding);

  // Writing what was read gives the same bytes.
  const fs::path again = dir.path / "again.json";
  write_state(again, q, pressure, contacts);
  CHECK(slurp(again) == slurp(file));
  CHECK(read_state<D>(file).size() == p.size());
}

TEMPLATE_TEST_CASE_SIG("a sheared state reads back bit-identical, its shear after the box", "[io]", ((int D), D),
                       2, 3) {
  TempDir dir;
  for (const double shear : {0.1 + 0.2, -0.5, 0.5, -0x1p-60}) {
    const auto [p, contacts] = frictional_scene<D>(17 + D, shear);
    const fs::path file = dir.path / "sheared.json";
    write_state(file, p, 0.25, contacts);
    const std::string text = slurp(file);
    const auto lines = split_lines(text);
    REQUIRE(lines.size() > 5);
    CHECK(lines[3].starts_with(R"("box": [)"));
    CHECK(lines[4] == "\"shear\": " + json(shear).dump() + ",");
    CHECK(lines[5].starts_with(R"("mu": )"));

    const Packing<D> q = read_state<D>(file);
    CHECK(same_bits(q.box.shear, shear));
    CHECK(same_bits(q.box.side, p.box.side));
    REQUIRE(q.size() == p.size());
    int mismatches = 0;
    for (std::size_t i = 0; i < p.positions.size(); ++i)
      if (!same_bits<D>(q.positions[i], p.positions[i])) ++mismatches;
    CHECK(mismatches == 0);
    REQUIRE(q.springs.size() == p.springs.size());
    write_state(dir.path / "again.json", q, 0.25, contacts);
    CHECK(slurp(dir.path / "again.json") == text);
  }
}

TEST_CASE("an unsheared state is written as before, without a shear key", "[io]") {
  Packing<2> p;
  p.box.side = 4.0;
  p.diameters = {1.0, 1.4};
  p.positions = {Vec<2>(0.5, 0.5), Vec<2>(3.25, 1.0)};
  p.mu = 0.0;
  const std::string phi = json(packing_fraction(p)).dump();
  CHECK(format_state(state_to_json<2>(p, 0.0, {})) ==
        "{\n\"format\": \"loosepack-state/1\",\n\"dim\": 2,\n\"box\": [4.0,4.0],\n\"mu\": 0.0,\n"
        "\"kn\": 1.0,\n\"kt\": 1.0,\n\"phi\": " + phi + ",\n\"pressure\": 0.0,\n\"diameters\": [1.0,1.4],\n"
        "\"positions\": [\n  [0.5,0.5],\n  [3.25,1.0]\n],\n\"contacts\": []\n}\n");
  // A state file without the key reads as unsheared; an explicit 0 is the same.
  json s = base_state();
  CHECK(state_from_json<3>(s).box.shear == 0.0);
  s["shear"] = 0;
  CHECK(state_from_json<3>(s).box.shear == 0.0);
  CHECK_FALSE(state_to_json<3>(state_from_json<3>(s), 0.0, {}).contains("shear"));
}

TEST_CASE("a sheared box moves the x images of the y faces on reading", "[io]") {
  // Particle 3 sits across the top face from particle 0: touching through the image moved
  // by shear L = 1 along x, not through the unsheared one.
  json s = base_state();
  s["shear"] = 0.25;
  s["positions"][3] = {1.5, 3.9, 0.5};
  s["contacts"].push_back({{"i", 0}, {"j", 3}});
  const Packing<3> p = state_from_json<3>(s);
  CHECK(p.box.shear == 0.25);
  REQUIRE(p.springs.size() == 2);
  CHECK(p.springs[1].j == 3);
  // Positions are wrapped into the tilted cell: x into [shear y, shear y + L).
  s["positions"][2] = {0.25, 4.5, 3.0};  // y = 4.5 folds to 0.5, moving x by -1 to -0.75
  CHECK(state_from_json<3>(s).positions[2] == Vec<3>(3.25, 0.5, 3.0));
  s["shear"] = 0.0;
  CHECK_THAT(input_error<3>(s), Contains("contacts[1]") && Contains("do not overlap"));
}

TEST_CASE("bad shears are refused with the key and the value named", "[io]") {
  const char* expected = "expected a finite number in [-0.5, 0.5]";
  json s = base_state();
  s["shear"] = 0.6;
  CHECK_THAT(input_error<3>(s), Contains("shear is 0.6") && Contains(expected));
  s["shear"] = -0.5000000000000001;
  CHECK_THAT(input_error<3>(s), Contains("shear is -0.5000000000000001") && Contains(expected));
  s["shear"] = std::nan("");
  CHECK_THAT(input_error<3>(s), Contains("shear is nan") && Contains(expected));
  s["shear"] = INFINITY;
  CHECK_THAT(input_error<3>(s), Contains("shear is inf"));
  s["shear"] = "0.1";
  CHECK_THAT(input_error<3>(s), Contains("shear is \"0.1\" (a string)") && Contains(expected));
  s["shear"] = nullptr;
  CHECK_THAT(input_error<3>(s), Contains("shear is null"));
  // In a file, an overflowing literal is inf.
  TempDir dir;
  json t = base_state();
  std::string text = format_state(t);
  text.insert(text.find("\"mu\""), "\"shear\": 1e999,\n");
  spit(dir.path / "big.json", text);
  CHECK_THROWS_WITH(read_state<3>(dir.path / "big.json"), Contains("big.json"));

  // The writer refuses a shear it could not read back.
  Packing<3> p = state_from_json<3>(base_state());
  p.box.shear = 0.75;
  CHECK_THROWS_AS(state_to_json<3>(p, 0.0, {}), RunError);
  p.box.shear = std::nan("");
  CHECK_THROWS_WITH(state_to_json<3>(p, 0.0, {}), Contains("shear"));
}

TEST_CASE("written states are one position per line, in the documented field order", "[io]") {
  auto p = random_packing<2>(default_diameters<2>(4), 0.5, 3);
  const std::string text = format_state(state_to_json<2>(p, 0.0, {}));
  const auto lines = split_lines(text);
  REQUIRE(lines.size() >= 4 + 11);
  CHECK(lines[1] == R"("format": "loosepack-state/1",)");
  CHECK(lines[2] == R"("dim": 2,)");
  CHECK(text.find(R"("positions": [)") < text.find(R"("contacts": [])"));
  CHECK(json::parse(text).at("positions").size() == 4);
}

TEST_CASE("positions are wrapped into the box on input and output", "[io]") {
  json s = base_state();
  s["positions"][2] = {-1.0, 4.5, 11.0};
  const auto p = state_from_json<3>(s);
  CHECK(p.positions[2][0] == 3.0);
  CHECK(p.positions[2][1] == 0.5);
  CHECK(p.positions[2][2] == 3.0);

  Packing<3> q = p;
  q.positions[3] = Vec<3>(-0.5, 8.25, 4.0);
  const json out = state_to_json<3>(q, 0.0, {});
  CHECK(out["positions"][3] == json({3.5, 0.25, 0.0}));
}

TEST_CASE("optional fields take their defaults", "[io]") {
  json s = base_state();
  s.erase("kn");
  s.erase("kt");
  s.erase("phi");
  s.erase("pressure");
  s.erase("contacts");
  const auto p = state_from_json<3>(s);
  CHECK(p.kn == 1.0);
  CHECK(p.kt == 1.0);
  CHECK(p.springs.empty());

  json t = base_state();
  t["contacts"][0].erase("spring");
  t["contacts"][0].erase("ft");
  t["contacts"][0].erase("fn");
  t["contacts"][0].erase("sliding");
  const auto q = state_from_json<3>(t);
  REQUIRE(q.springs.size() == 1);
  CHECK(q.springs[0].spring == Vec<3>::Zero());

  // A frictionless state carries no springs, whatever the file lists.
  json u = base_state();
  u["mu"] = 0;
  CHECK(state_from_json<3>(u).springs.empty());

  // Integral doubles are accepted where integers are expected.
  json v = base_state();
  v["dim"] = 3.0;
  v["contacts"][0]["j"] = 1.0;
  CHECK(state_from_json<3>(v).springs.at(0).j == 1);
}

// Compares a scene with its text copy (`# dim N L`, then coordinates and diameter per line),
// when that copy sits beside the JSON file.
template <int D>
void check_against_text_copy(const Packing<D>& p, const fs::path& txt_path) {
  std::ifstream txt(txt_path);
  if (!txt) {
    WARN("no text copy at " << txt_path << "; compared with the reference values only");
    return;
  }
  std::string hash;
  int dim = 0, n = 0;
  double side = 0.0;
  txt >> hash >> dim >> n >> side;
  REQUIRE(dim == D);
  REQUIRE(n == p.size());
  CHECK(same_bits(side, p.box.side));
  int mismatches = 0;
  for (std::size_t i = 0; i < p.diameters.size(); ++i) {
    Vec<D> x;
    double d = 0.0;
    for (int k = 0; k < D; ++k) txt >> x[k];
    txt >> d;
    if (!same_bits<D>(x, p.positions[i]) || !same_bits(d, p.diameters[i])) ++mismatches;
  }
  CHECK(txt);
  CHECK(mismatches == 0);
}

TEST_CASE("the shared scenes read correctly", "[io]") {
  const fs::path scenes = LOOSEPACK_SCENES_DIR;

  SECTION("3D, phi = 0.65") {
    const json j = read_json_file(scenes / "s3d_065.json");
    REQUIRE(read_state_dimension(j) == 3);
    const auto p = state_from_json<3>(j);
    CHECK(p.size() == 1024);
    CHECK(packing_fraction(p) == Approx(0.65).epsilon(1e-12));
    CHECK(p.mu == 0.0);
    CHECK(p.kn == 1.0);
    CHECK(p.springs.empty());
    CHECK(std::count(p.diameters.begin(), p.diameters.end(), 1.0) == 1024);
    // Reference values from the text copy, full precision.
    CHECK(same_bits(p.box.side, 9.3783925597643769));
    CHECK(same_bits<3>(p.positions[0], Vec<3>(9.3576731198321479, 1.9075414648979983, 7.9324184385558514)));
    CHECK(same_bits<3>(p.positions[1023], Vec<3>(6.512643996055238, 0.23426960839670069, 2.2405622458515362)));
    check_against_text_copy(p, scenes / "s3d_065.txt");
  }

  SECTION("2D, phi = 0.86") {
    const auto p = read_state<2>(scenes / "s2d_086.json");
    CHECK(p.size() == 1024);
    CHECK(packing_fraction(p) == Approx(0.86).epsilon(1e-12));
    CHECK(std::count(p.diameters.begin(), p.diameters.end(), 1.0) == 512);
    CHECK(std::count(p.diameters.begin(), p.diameters.end(), 1.4) == 512);
    CHECK(same_bits(p.box.side, 37.20287911764327));
    CHECK(same_bits<2>(p.positions[0], Vec<2>(3.0885683982757253, 3.6465417967217766)));
    CHECK(same_bits<2>(p.positions[513], Vec<2>(23.153025103720452, 22.602612331494676)));
    CHECK(same_bits<2>(p.positions[1023], Vec<2>(7.9613926445671384, 24.996468710220281)));
    CHECK(same_bits(p.diameters[513], 1.3999999999999999));
    check_against_text_copy(p, scenes / "s2d_086.txt");
  }

  SECTION("the wrong dimension is refused") {
    const json j = read_json_file(scenes / "s2d_086.json");
    CHECK_THAT(input_error<3>(j), Contains("dim"));
  }
}

TEST_CASE("malformed states are refused with the field named", "[io]") {
  struct Case {
    const char* what;
    std::function<void(json&)> change;
    std::vector<std::string> expected;  // substrings of the message
  };
  const std::vector<Case> cases = {
      {"wrong format string", [](json& s) { s["format"] = "loosepack-state/2"; }, {"format", "loosepack-state/2"}},
      {"missing format", [](json& s) { s.erase("format"); }, {"format"}},
      {"not an object", [](json& s) { s = json::array({1, 2}); }, {"object"}},
      {"dim 4", [](json& s) { s["dim"] = 4; }, {"dim", "4"}},
      {"dim as a string", [](json& s) { s["dim"] = "3"; }, {"dim", "\"3\""}},
      {"dim 2.5", [](json& s) { s["dim"] = 2.5; }, {"dim", "2.5"}},
      {"dim mismatch", [](json& s) { s["dim"] = 2; }, {"dim", "3D"}},
      {"box negative", [](json& s) { s["box"] = {-4.0, -4.0, -4.0}; }, {"box[0]", "-4"}},
      {"box zero", [](json& s) { s["box"] = {0, 0, 0}; }, {"box[0]", "0"}},
      {"box NaN as a string", [](json& s) { s["box"][1] = "nan"; }, {"box[1]", "\"nan\""}},
      {"box null", [](json& s) { s["box"][2] = nullptr; }, {"box[2] is null"}},
      {"box sides differ", [](json& s) { s["box"] = {4.0, 4.0, 5.0}; }, {"box", "cubic"}},
      {"box with 2 entries in 3D", [](json& s) { s["box"] = {4.0, 4.0}; }, {"box", "2 entries"}},
      {"box a number", [](json& s) { s["box"] = 4.0; }, {"box", "array"}},
      {"mu missing", [](json& s) { s.erase("mu"); }, {"mu"}},
      {"mu negative", [](json& s) { s["mu"] = -0.1; }, {"mu", "-0.1"}},
      {"mu a boolean", [](json& s) { s["mu"] = true; }, {"mu", "true"}},
      {"kn zero", [](json& s) { s["kn"] = 0; }, {"kn", "0"}},
      {"kt negative", [](json& s) { s["kt"] = -1; }, {"kt", "-1"}},
      {"phi a string", [](json& s) { s["phi"] = "0.6"; }, {"phi", "\"0.6\""}},
      {"pressure null", [](json& s) { s["pressure"] = nullptr; }, {"pressure is null"}},
      {"diameters length mismatch", [](json& s) { s["diameters"].push_back(1.0); }, {"positions", "diameters", "5"}},
      {"single particle", [](json& s) { s["diameters"] = {1.0}; s["positions"] = {{0.5, 0.5, 0.5}}; s.erase("contacts"); }, {"diameters", "at least 2"}},
      {"negative diameter", [](json& s) { s["diameters"][1] = -1.0; }, {"diameters[1]", "-1"}},
      {"zero diameter", [](json& s) { s["diameters"][3] = 0.0; }, {"diameters[3]"}},
      {"diameters an object", [](json& s) { s["diameters"] = json::object(); }, {"diameters", "an object"}},
      {"position with 2 components in 3D", [](json& s) { s["positions"][1] = {1.4, 0.5}; }, {"positions[1]", "2 components"}},
      {"position not an array", [](json& s) { s["positions"][2] = 3.0; }, {"positions[2]", "array"}},
      {"NaN position as null", [](json& s) { s["positions"][3][1] = nullptr; }, {"positions[3][1] is null, expected a finite number"}},
      {"position far outside the box", [](json& s) { s["positions"][1][0] = 1e300; }, {"positions[1][0]", "1e+300"}},
      {"NaN position as a string", [](json& s) { s["positions"][0][0] = "nan"; }, {"positions[0][0]", "\"nan\""}},
      {"contacts not an array", [](json& s) { s["contacts"] = json::object(); }, {"contacts"}},
      {"contact not an object", [](json& s) { s["contacts"][0] = {0, 1}; }, {"contacts[0]", "object"}},
      {"contact i == j", [](json& s) { s["contacts"][0]["j"] = 0; }, {"contacts[0]", "i = j"}},
      {"contact i out of range", [](json& s) { s["contacts"][0]["i"] = -1; }, {"contacts[0].i", "-1"}},
      {"contact j out of range", [](json& s) { s["contacts"][0]["j"] = 4; }, {"contacts[0].j", "[0, 3]"}},
      {"contact i > j", [](json& s) { s["contacts"][0]["i"] = 1; s["contacts"][0]["j"] = 0; }, {"contacts[0]", "i < j"}},
      {"contact index a string", [](json& s) { s["contacts"][0]["i"] = "0"; }, {"contacts[0].i", "string"}},
      {"contact missing j", [](json& s) { s["contacts"][0].erase("j"); }, {"contacts[0]", "\"j\""}},
      {"duplicate contact", [](json& s) { s["contacts"].push_back({{"i", 0}, {"j", 1}}); }, {"contacts[1]", "repeats contacts[0]"}},
      {"non-overlapping contact", [](json& s) { s["contacts"][0]["j"] = 3; }, {"contacts[0]", "0 and 3", "overlap", "gap 1"}},
      {"spring with wrong length", [](json& s) { s["contacts"][0]["spring"] = {0.0, 0.01}; }, {"contacts[0].spring", "2 components"}},
      {"spring with a string", [](json& s) { s["contacts"][0]["spring"][1] = "x"; }, {"contacts[0].spring[1]"}},
      {"ft with wrong length", [](json& s) { s["contacts"][0]["ft"] = {0.0}; }, {"contacts[0].ft"}},
      {"fn a string", [](json& s) { s["contacts"][0]["fn"] = "big"; }, {"contacts[0].fn", "\"big\""}},
      {"sliding a number", [](json& s) { s["contacts"][0]["sliding"] = 1; }, {"contacts[0].sliding", "true or false"}},
      {"unknown contact field", [](json& s) { s["contacts"][0]["sprng"] = {0, 0, 0}; }, {"contacts[0]", "sprng"}},
      {"unknown top-level field", [](json& s) { s["positons"] = json::array(); }, {"unknown field", "positons"}},
      {"missing positions", [](json& s) { s.erase("positions"); }, {"positions"}},
  };
  for (const auto& c : cases) {
    DYNAMIC_SECTION(c.what) {
      json s = base_state();
      REQUIRE_NOTHROW(state_from_json<3>(s));
      c.change(s);
      const std::string message = input_error<3>(s);
      for (const auto& part : c.expected) CHECK_THAT(message, Contains(part));
    }
  }
}

TEST_CASE("the state dimension is read and checked before the rest", "[io]") {
  json s = base_state();
  CHECK(read_state_dimension(s) == 3);
  s["dim"] = 4;
  REQUIRE_THROWS_AS(read_state_dimension(s), InputError);
  CHECK_THROWS_WITH(read_state_dimension(s, "x.json"), Contains("x.json") && Contains("dim"));
  s.erase("dim");
  CHECK_THROWS_WITH(read_state_dimension(s), Contains("dim"));
}

TEST_CASE("bad files are refused with the file named", "[io]") {
  TempDir dir;
  const std::string good = format_state(base_state());

  SECTION("missing file") {
    const auto path = dir.path / "nothing.json";
    CHECK_THAT(input_error_from_file(path), Contains("nothing.json"));
  }
  SECTION("a folder") {
    CHECK_THAT(input_error_from_file(dir.path), Contains(dir.path.string()));
  }
  SECTION("truncated file") {
    const auto path = dir.path / "cut.json";
    spit(path, good.substr(0, good.size() / 2));
    const std::string message = input_error_from_file(path);
    CHECK_THAT(message, Contains("cut.json") && Contains("byte"));
  }
  SECTION("empty file") {
    const auto path = dir.path / "empty.json";
    spit(path, "");
    CHECK_THAT(input_error_from_file(path), Contains("empty.json") && Contains("byte"));
  }
  SECTION("a NaN token") {
    const auto path = dir.path / "nan.json";
    std::string text = good;
    text.replace(text.find("0.5"), 3, "NaN");
    spit(path, text);
    CHECK_THAT(input_error_from_file(path), Contains("nan.json") && Contains("byte"));
  }
  SECTION("a repeated key") {
    const auto path = dir.path / "twice.json";
    spit(path, R"({"dim": 3, "box": [1, 1, 1], "box": [2, 2, 2]})");
    CHECK_THAT(input_error_from_file(path), Contains("twice.json") && Contains("\"box\""));
  }
  SECTION("state errors name the file") {
    const auto path = dir.path / "bad_mu.json";
    json s = base_state();
    s["mu"] = -1;
    spit(path, s.dump());
    try {
      read_state<3>(path);
      FAIL("no InputError");
    } catch (const InputError& e) {
      CHECK_THAT(std::string(e.what()), Contains("bad_mu.json") && Contains("mu"));
    }
  }
}

TEST_CASE("a contact touching to within the rounding of wrapped positions reads back", "[io]") {
  // A checkpoint listed this pair from unwrapped coordinates; from the wrapped ones written,
  // its distance is 1.0000000000000002 against a reach of 1.
  json s = base_state();
  s["positions"][1] = {0.5 + 1.0000000000000002, 0.5, 0.5};
  REQUIRE(s["positions"][1][0].get<double>() - 0.5 > 1.0);
  const Packing<3> p = state_from_json<3>(s);
  REQUIRE(p.springs.size() == 1);
  CHECK(p.springs[0].i == 0);
  CHECK(p.springs[0].j == 1);
  // A real gap, however small against the particles, is still refused.
  s["positions"][1] = {0.5 + 1.0 + 1e-12, 0.5, 0.5};
  CHECK_THAT(input_error<3>(s), Contains("do not overlap"));
}

TEST_CASE("the writer refuses what it could not read back", "[io]") {
  auto p = random_packing<3>(default_diameters<3>(8), 0.3, 1);
  CHECK_THROWS_AS(state_to_json<3>(p, std::nan(""), {}), RunError);
  ContactReport<3> c;
  c.i = 2;
  c.j = 1;
  CHECK_THROWS_AS(state_to_json<3>(p, 0.0, {c}), RunError);
  p.positions[4][1] = INFINITY;
  CHECK_THROWS_WITH(state_to_json<3>(p, 0.0, {}), Contains("positions[4][1]"));
}

TEST_CASE("files are written atomically", "[io]") {
  TempDir dir;
  const auto target = dir.path / "out.txt";
  write_file_atomically(target, "first");
  CHECK(slurp(target) == "first");
  write_file_atomically(target, "second, longer");
  CHECK(slurp(target) == "second, longer");
  write_file_atomically(target, "");
  CHECK(slurp(target).empty());
  // Only the target is left behind, no temporary file.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path)) ++entries;
  CHECK(entries == 1);

  const auto missing = dir.path / "no_such_folder" / "out.txt";
  CHECK_THROWS_AS(write_file_atomically(missing, "x"), InputError);
  CHECK_THROWS_WITH(write_file_atomically(missing, "x"), Contains(missing.string()));

  spit(dir.path / "plain", "x");
  CHECK_THROWS_AS(write_file_atomically(dir.path / "plain" / "out.txt", "x"), InputError);
  fs::create_directory(dir.path / "sub");
  CHECK_THROWS_AS(write_file_atomically(dir.path / "sub", "x"), InputError);

  if (::geteuid() != 0) {  // root writes anywhere
    const auto locked = dir.path / "locked";
    fs::create_directory(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
    CHECK_THROWS_WITH(write_file_atomically(locked / "out.txt", "x"),
                      Contains((locked / "out.txt").string()) && Contains("not writable"));
    fs::permissions(locked, fs::perms::owner_all);
  }
}

TEMPLATE_TEST_CASE_SIG("extended XYZ has the lattice, species, positions and radii", "[io]",
                       ((int D), D), 2, 3) {
  auto p = random_packing<D>(default_diameters<D>(6), 0.4, 11);
  p.diameters[1] = 1.2;  // three kinds in 2D, two in 3D
  const std::string text = to_extended_xyz(p);
  const auto lines = split_lines(text);
  REQUIRE(lines.size() == 8);
  CHECK(lines[0] == "6");
  char side[64];
  std::snprintf(side, sizeof side, "%.17g", p.box.side);
  const std::string s = side;
  if constexpr (D == 3) {
    CHECK(lines[1] == "Lattice=\"" + s + " 0 0 0 " + s + " 0 0 0 " + s +
                          "\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T T\"");
  } else {
    CHECK(lines[1] == "Lattice=\"" + s + " 0 0 0 " + s +
                          " 0 0 0 1.3999999999999999\" Properties=species:S:1:pos:R:3:radius:R:1 "
                          "pbc=\"T T F\"");
  }
  for (int i = 0; i < 6; ++i) {
    const auto words = split_words(lines[static_cast<std::size_t>(i) + 2]);
    REQUIRE(words.size() == 5);
    const auto ui = static_cast<std::size_t>(i);
    CHECK(same_bits(std::stod(words[1]), p.positions[ui][0]));
    CHECK(same_bits(std::stod(words[2]), p.positions[ui][1]));
    CHECK(same_bits(std::stod(words[3]), D == 3 ? p.positions[ui][D - 1] : 0.0));
    CHECK(same_bits(std::stod(words[4]), 0.5 * p.diameters[ui]));
  }
  // Smallest diameter first.
  CHECK(split_words(lines[2])[0] == xyz_species_name(0));
  CHECK(split_words(lines[3])[0] == xyz_species_name(1));
  CHECK(split_words(lines[7])[0] == xyz_species_name(D == 2 ? 2 : 0));

  TempDir dir;
  write_xyz(dir.path / "p.xyz", p);
  CHECK(slurp(dir.path / "p.xyz") == text);
}

TEST_CASE("extended XYZ of a sheared box tilts the second lattice vector", "[io]") {
  auto p = random_packing<3>(default_diameters<3>(6), 0.4, 11);
  p.box.shear = -0.25;
  const auto lines = split_lines(to_extended_xyz(p));
  REQUIRE(lines.size() == 8);
  char side[64], tilt[64];
  std::snprintf(side, sizeof side, "%.17g", p.box.side);
  std::snprintf(tilt, sizeof tilt, "%.17g", -0.25 * p.box.side);
  const std::string s = side;
  CHECK(lines[1] == "Lattice=\"" + s + " 0 0 " + tilt + " " + s + " 0 0 0 " + s +
                        "\" Properties=species:S:1:pos:R:3:radius:R:1 pbc=\"T T T\" shear=-0.25");
}

TEST_CASE("XYZ species names are distinct element symbols", "[io]") {
  CHECK(xyz_species_name(0) == "B");
  CHECK(xyz_species_name(1) == "C");
  CHECK(xyz_species_name(13) == "Y");
  CHECK(xyz_species_name(14) == "He");
  CHECK(xyz_species_name(117) == "Og");
  CHECK(xyz_species_name(118) == "X");
  std::set<std::string> names;
  for (int k = 0; k < 118; ++k) names.insert(xyz_species_name(k));
  CHECK(names.size() == 118);
}
