#pragma once
// What produced a result: the command line, the time and the machine, for the records of
// sweeps and reference data.
#include <ctime>
#include <string>

#include <nlohmann/json.hpp>

namespace loosepack::sweep {

// This process's command line, arguments quoted where they need it.
std::string this_command_line();
// "2026-12-13T22:43:16Z"
std::string utc_time(std::time_t t);
// CPU model, cores, memory and the loosepack version.
nlohmann::json machine_description();

}  // namespace loosepack::sweep
