#include "loosepack/bench/record.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"

namespace loosepack::bench {

namespace {

using nlohmann::json;
namespace lm = minimise;

constexpr std::array<lm::Termination, 6> terminations = {
    lm::Termination::Converged,        lm::Termination::BudgetExhausted,
    lm::Termination::Stalled,          lm::Termination::LineSearchFailed,
    lm::Termination::Diverged,         lm::Termination::StoppedByCallback};

std::string brief(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  return s.size() <= 60 ? s : s.substr(0, 56) + "...";
}

// JSON has no NaN or infinity: null stands for NaN (the accuracy columns of a run that has
// none), strings for the infinities (a diverged run's residual).
json real_to_json(double x) {
  if (std::isnan(x)) return nullptr;
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return x;
}

// The fields of one JSON object, read by name; finish() refuses any that were not read.
class Fields {
 public:
  Fields(const json& j, const std::string& source, std::string path)
      : j_(j), source_(source), path_(std::move(path)) {
    if (!j.is_object()) fail(fmt::format("{} is {}, expected an object", path_, brief(j)));
  }

  const json& at(const char* key) {
    read_.emplace_back(key);
    const auto it = j_.find(key);
    if (it == j_.end()) fail(fmt::format("{} has no field '{}'", path_, key));
    return *it;
  }
  std::string name(const char* key) const { return path_ + "." + key; }
  bool has(const char* key) const { return j_.contains(key); }

  double real(const char* key) { return real_from(at(key), name(key)); }
  double real_from(const json& v, const std::string& name) const {
    if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (v == "inf") return std::numeric_limits<double>::infinity();
    if (v == "-inf") return -std::numeric_limits<double>::infinity();
    if (!v.is_number()) fail(fmt::format("{} is {}, expected a number, null or \"inf\"", name, brief(v)));
    return v.get<double>();
  }

  template <class I>
  I integer(const char* key) { return integer_from<I>(at(key), name(key)); }
  template <class I>
  I integer_from(const json& v, const std::string& name) const {
    // Checked before the cast, which is undefined beyond the integer's range.
    const bool in_range =
        v.is_number_unsigned()
            ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<I>::max())
            : v.is_number_integer() && v.get<std::int64_t>() >= std::numeric_limits<I>::min() &&
                  v.get<std::int64_t>() <= std::numeric_limits<I>::max();
    if (!in_range) fail(fmt::format("{} is {}, expected an integer in range", name, brief(v)));
    return static_cast<I>(v.get<std::int64_t>());
  }

  bool boolean(const char* key) {
    const json& v = at(key);
    if (!v.is_boolean()) fail(fmt::format("{} is {}, expected true or false", name(key), brief(v)));
    return v.get<bool>();
  }
  std::string text(const char* key) {
    const json& v = at(key);
    if (!v.is_string()) fail(fmt::format("{} is {}, expected a string", name(key), brief(v)));
    return v.get<std::string>();
  }

  void finish() const {
    for (const auto& [key, value] : j_.items())
      if (std::find(read_.begin(), read_.end(), key) == read_.end())
        fail(fmt::format("{} has an unknown field '{}'", path_, key));
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}: {}", source_, what));
  }

 private:
  const json& j_;
  const std::string& source_;
  std::string path_;
  std::vector<std::string> read_;
};

json summary_to_json(const lm::Summary& s) {
  return {{"method", lm::to_string(s.method)},
          {"termination", lm::to_string(s.termination)},
          {"iterations", s.iterations},
          {"force_evals", s.force_evals},
          {"energy", real_to_json(s.energy)},
          {"max_force", real_to_json(s.max_force)},
          {"max_residual", real_to_json(s.max_residual)},
          {"wall_seconds", real_to_json(s.wall_seconds)}};
}

lm::Summary summary_from_json(Fields f) {
  lm::Summary s;
  const std::string method = f.text("method");
  const auto m = lm::parse_method(method);
  if (!m) f.fail(fmt::format("{} is \"{}\", not a method", f.name("method"), method));
  s.method = *m;
  const std::string termination = f.text("termination");
  const auto t = std::find_if(terminations.begin(), terminations.end(),
                              [&](lm::Termination x) { return lm::to_string(x) == termination; });
  if (t == terminations.end())
    f.fail(fmt::format("{} is \"{}\", not a termination", f.name("termination"), termination));
  s.termination = *t;
  s.iterations = f.integer<long>("iterations");
  s.force_evals = f.integer<long>("force_evals");
  s.energy = f.real("energy");
  s.max_force = f.real("max_force");
  s.max_residual = f.real("max_residual");
  s.wall_seconds = f.real("wall_seconds");
  f.finish();
  return s;
}

}  // namespace

std::string record_file_name(const std::string& kind, const std::string& scene,
                             const std::string& method, int repeat) {
  return fmt::format("{}-{}-{}-{}.json", kind, scene, method, repeat);
}

json run_to_json(const RunResult& r) {
  json trace = json::array();
  for (const auto& p : r.trace)
    trace.push_back({real_to_json(p.seconds), p.force_evals, real_to_json(p.residual)});
  return {{"scene", r.scene},
          {"group", r.group},
          {"dim", r.dim},
          {"n", r.n},
          {"method", r.method},
          {"repeat", r.repeat},
          {"applicable", r.applicable},
          {"summary", summary_to_json(r.summary)},
          {"wall_seconds", real_to_json(r.wall_seconds)},
          {"force_evals", r.force_evals},
          {"iterations", r.iterations},
          {"trace", trace},
          {"newton_steps_to_1e13", r.newton_steps_to_1e13},
          {"start_residual", real_to_json(r.start_residual)},
          {"phi", real_to_json(r.phi)},
          {"pressure", real_to_json(r.pressure)},
          {"energy_per_particle", real_to_json(r.energy_per_particle)},
          {"z", real_to_json(r.z)},
          {"contacts", r.contacts},
          {"rattlers", r.rattlers},
          {"energy_error", real_to_json(r.energy_error)},
          {"distance_to_own", real_to_json(r.distance_to_own)},
          {"distance_to_reference", real_to_json(r.distance_to_reference)},
          {"energy_to_reference", real_to_json(r.energy_to_reference)}};
}

RunResult run_from_json(const json& j, const std::string& source) {
  Fields f(j, source, "run");
  RunResult r;
  r.scene = f.text("scene");
  r.group = f.text("group");
  r.dim = f.integer<int>("dim");
  if (r.dim != 2 && r.dim != 3) f.fail(fmt::format("run.dim is {}, expected 2 or 3", r.dim));
  r.n = f.integer<int>("n");
  r.method = f.text("method");
  r.repeat = f.integer<int>("repeat");
  if (r.repeat < 0) f.fail(fmt::format("run.repeat is {}, expected >= 0", r.repeat));
  r.applicable = f.boolean("applicable");
  r.summary = summary_from_json(Fields(f.at("summary"), source, "run.summary"));
  r.wall_seconds = f.real("wall_seconds");
  r.force_evals = f.integer<long>("force_evals");
  r.iterations = f.integer<long>("iterations");
  const json& trace = f.at("trace");
  if (!trace.is_array()) f.fail(fmt::format("run.trace is {}, expected an array", brief(trace)));
  for (std::size_t k = 0; k < trace.size(); ++k) {
    const std::string name = fmt::format("run.trace[{}]", k);
    const json& p = trace[k];
    if (!p.is_array() || p.size() != 3)
      f.fail(fmt::format("{} is {}, expected [seconds, force_evals, residual]", name, brief(p)));
    r.trace.push_back({f.real_from(p[0], name + "[0]"), f.integer_from<long>(p[1], name + "[1]"),
                       f.real_from(p[2], name + "[2]")});
  }
  r.newton_steps_to_1e13 = f.integer<long>("newton_steps_to_1e13");
  r.start_residual = f.real("start_residual");
  r.phi = f.real("phi");
  r.pressure = f.real("pressure");
  r.energy_per_particle = f.real("energy_per_particle");
  r.z = f.real("z");
  r.contacts = f.integer<int>("contacts");
  r.rattlers = f.integer<int>("rattlers");
  r.energy_error = f.real("energy_error");
  r.distance_to_own = f.real("distance_to_own");
  r.distance_to_reference = f.real("distance_to_reference");
  r.energy_to_reference = f.real("energy_to_reference");
  f.finish();
  return r;
}

json record_to_json(const RunRecord& r) {
  return {{"format", record_format},
          {"kind", r.kind},
          {"settings",
           {{"quick", r.settings.quick}, {"repeats", r.settings.repeats}, {"budget", r.settings.budget},
            {"threads", r.settings.threads}}},
          {"run", run_to_json(r.run)}};
}

RunRecord record_from_json(const json& j, const std::string& source) {
  Fields f(j, source, "record");
  if (const std::string format = f.text("format"); format != record_format)
    f.fail(fmt::format("format is \"{}\", expected \"{}\"", format, record_format));
  RunRecord r;
  r.kind = f.text("kind");
  if (r.kind != "suite" && r.kind != "scaling")
    f.fail(fmt::format("kind is \"{}\", expected \"suite\" or \"scaling\"", r.kind));
  Fields s(f.at("settings"), source, "settings");
  r.settings.quick = s.boolean("quick");
  r.settings.repeats = s.integer<int>("repeats");
  r.settings.budget = s.integer<long>("budget");
  // Records of builds without threads ran on one.
  r.settings.threads = s.has("threads") ? s.integer<int>("threads") : 1;
  s.finish();
  r.run = run_from_json(f.at("run"), source);
  f.finish();
  return r;
}

}  // namespace loosepack::bench
