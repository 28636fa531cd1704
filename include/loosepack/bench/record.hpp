#pragma once
// One finished benchmark run as JSON: the record `loosepack bench` writes to OUT/records/ as
// soon as the run ends, and `--resume` reads back. It holds the RunResult with its trace and
// the settings the run was made with. Doubles round-trip bit for bit (nlohmann writes them
// shortest-round-trip); NaN is written as null, infinities as "inf" and "-inf".
#include <string>

#include <nlohmann/json.hpp>

#include "loosepack/bench/run.hpp"

namespace loosepack::bench {

inline constexpr const char* record_format = "loosepack-bench-run/1";

// What decides whether a record can stand for a run of another invocation.
struct RecordSettings {
  bool quick = false;
  int repeats = 0;
  long budget = 0;  // force evaluations allowed to the run
  int threads = 1;  // --threads: the same results, other timings

  bool operator==(const RecordSettings&) const = default;
};

struct RunRecord {
  std::string kind;  // "suite" (runs.csv, summary.csv) or "scaling" (scaling.csv)
  RecordSettings settings;
  RunResult run;
};

// KIND-SCENE-METHOD-REPEAT.json, e.g. suite-s2d_086-fire-0.json.
std::string record_file_name(const std::string& kind, const std::string& scene,
                             const std::string& method, int repeat);

nlohmann::json run_to_json(const RunResult& r);
// Throws InputError, prefixed by source, for a missing or unknown field, a wrong
// type, an integer out of range or an unknown method or termination.
RunResult run_from_json(const nlohmann::json& j, const std::string& source);

nlohmann::json record_to_json(const RunRecord& r);
// As run_from_json; also refuses another format and a kind other than suite or scaling.
RunRecord record_from_json(const nlohmann::json& j, const std::string& source);

}  // namespace loosepack::bench
