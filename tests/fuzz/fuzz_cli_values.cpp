// libFuzzer target: the values of `loosepack decompress` as its flags hand them over. The
// input is lines: --history, --prep, --minimiser, then --dim, --n, --mu, --seed, --phi-init,
// --kt-ratio, --tol, --max-evals, --stall-window, --resolution, each converted as CLI11
// converts it. Then the checks of the command run: a configuration they accept must be
// usable as it is, starting with its history interval.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "loosepack/protocol/decompression.hpp"

using namespace loosepack;

namespace {

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz_cli_values: %s\n", what.c_str());
  std::abort();
}

// False where CLI11 would refuse the value (exit 2 before the command runs).
template <class T>
bool convert(const std::vector<std::string>& lines, std::size_t k, T& out) {
  return k >= lines.size() || CLI::detail::lexical_cast(lines[k], out);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> lines;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(in, line);) lines.push_back(line);

  DecompressionConfig c;
  if (lines.size() > 0) c.history = lines[0];
  if (lines.size() > 1) c.prep = lines[1];
  const std::string minimiser = lines.size() > 2 ? lines[2] : "fire";
  if (!convert(lines, 3, c.dim) || !convert(lines, 4, c.n) || !convert(lines, 5, c.mu) ||
      !convert(lines, 6, c.seed) || !convert(lines, 7, c.phi_init) || !convert(lines, 8, c.kt_ratio) ||
      !convert(lines, 9, c.minimiser.tol) || !convert(lines, 10, c.minimiser.max_force_evals) ||
      !convert(lines, 11, c.minimiser.stall_window) || !convert(lines, 12, c.resolution))
    return 0;

  const auto method = minimise::parse_method(minimiser);
  if (method && minimise::to_string(*method) != minimiser) finding("parse_method is not the inverse of to_string");
  if (method) c.method = *method;
  std::string why;
  if (!c.is_valid(&why)) {
    if (why.empty()) finding("is_valid refused without a reason");
    return 0;
  }
  // What the protocol makes of an accepted history.
  const int reset = history_reset_interval(c.history);
  if (c.history == "static" ? reset != 0 : c.history == "none" ? reset != 1 : reset < 1)
    finding("history '" + c.history + "' was accepted but gives the interval " + std::to_string(reset));
  return 0;
}
