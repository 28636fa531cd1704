#include "figures.hpp"

#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

#include "loosepack/io/shell_quote.hpp"

namespace loosepack::cli {

void draw_figures(const std::string& who, const std::string& python, const std::string& script,
                  const std::string& folder) {
  const std::string cmd = shell_quoted(python) + " " + shell_quoted(script) + " " + shell_quoted(folder);
  if (std::system(cmd.c_str()) != 0)
    fmt::print(stderr, "{}: figures not drawn ({} failed; needs python3-matplotlib)\n", who, cmd);
}

}  // namespace loosepack::cli
