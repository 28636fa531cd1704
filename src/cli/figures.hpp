#pragma once
// Figures are drawn by a Python script with matplotlib, outside the executable.
#include <string>

namespace loosepack::cli {

// Runs `python script folder`. The figures are optional (the CSV files are the result), so
// a failure is reported on stderr with the command, prefixed by who, and is not fatal.
void draw_figures(const std::string& who, const std::string& python, const std::string& script,
                  const std::string& folder);

}  // namespace loosepack::cli
