#pragma once
// A packing written as a state file with its measured contacts and pressure.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "loosepack/core/packing.hpp"

namespace loosepack {

template <int D>
nlohmann::json packing_state_json(const Packing<D>& p);

template <int D>
void write_packing_state(const std::filesystem::path& path, const Packing<D>& p);

}  // namespace loosepack
