#pragma once
// Quoting for command lines handed to a shell (plot scripts, task lines, provenance).
#include <string>
#include <string_view>

namespace loosepack {

// s between single quotes, each ' written as '\'' : safe for any content.
inline std::string shell_quoted(std::string_view s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q.append("'\\''");
    else q.push_back(c);
  }
  q.push_back('\'');
  return q;
}

}  // namespace loosepack
