#pragma once
// The state file `loosepack-state/1` (DESIGN.md section 7): box, material constants,
// diameters, positions and the contact list with its committed springs.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loosepack/core/packing.hpp"

namespace loosepack {

inline constexpr const char* state_format = "loosepack-state/1";

// One contact as written to a state file, i < j.
template <int D>
struct ContactReport {
  int i = 0;
  int j = 0;
  Vec<D> spring = Vec<D>::Zero();  // committed xi
  double fn = 0.0;
  Vec<D> ft = Vec<D>::Zero();      // tangential force on i
  bool sliding = false;
};

// The state as JSON. phi is packing_fraction(p); positions are wrapped into the box (Box::wrap);
// "shear" follows "box" only when the box is sheared. The springs written are those of `contacts` (p.springs is not consulted: the reports carry
// the committed springs). Throws RunError for non-finite numbers or inconsistent contacts,
// which could not be read back.
template <int D>
nlohmann::json state_to_json(const Packing<D>& p, double pressure,
                             const std::vector<ContactReport<D>>& contacts);

// Text of a state in the field order of DESIGN.md section 7, one line per position and per
// contact. Doubles are printed shortest-round-trip, so reading them back is bit-identical.
std::string format_state(const nlohmann::json& state);

// format_state(state_to_json(...)), written atomically.
template <int D>
void write_state(const std::filesystem::path& path, const Packing<D>& p, double pressure,
                 const std::vector<ContactReport<D>>& contacts);

// Parses a JSON file. Throws InputError naming the file when it is missing, unreadable or
// not valid JSON (with the byte position), or when an object repeats a key.
nlohmann::json read_json_file(const std::filesystem::path& path);

// The `dim` of a state (2 or 3), checked, so that the caller can pick D.
// `source` prefixes error messages (a file name, say).
int read_state_dimension(const nlohmann::json& state, const std::string& source = "state");

// Reads and validates a state. Every failure throws InputError naming the field and the
// bad value. Positions are wrapped into the box; phi, pressure, fn, ft are checked for type
// and ignored; kn and kt default to 1, shear to 0 (|shear| <= 1/2). Listed springs go into Packing::springs in file
// order, except in a frictionless state (mu = 0), which has no springs.
template <int D>
Packing<D> state_from_json(const nlohmann::json& state, const std::string& source = "state");

// read_json_file + state_from_json, with the file name in error messages.
template <int D>
Packing<D> read_state(const std::filesystem::path& path);

}  // namespace loosepack
