// libFuzzer target: the state reader (loosepack-state/1, 2D and 3D) on arbitrary bytes.
// Bad input must end in InputError; anything else (another exception, a crash, a sanitizer
// report) is a finding. A state that reads must also be written as the CLI writes it (its
// contacts measured by the force loop) and read back to the same packing.
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_input.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/io/packing_output.hpp"
#include "loosepack/io/state_json.hpp"

using namespace loosepack;

namespace {

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_state: %s\n", what);
  std::abort();
}

template <int D>
void round_trip(const nlohmann::json& state) {
  const Packing<D> p = state_from_json<D>(state, "input");
  const std::string text = format_state(packing_state_json(p));
  Packing<D> q;
  try {
    q = state_from_json<D>(nlohmann::json::parse(text), "written");
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n%s", e.what(), text.c_str());
    finding("a state that was read and written does not read back");
  }
  if (q.size() != p.size() || !same(q.box.side, p.box.side) || !same(q.mu, p.mu) ||
      !same(q.kn, p.kn) || !same(q.kt, p.kt))
    finding("the state read back differs in size, box or constants");
  for (int i = 0; i < p.size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!same(q.diameters[k], p.diameters[k])) finding("a diameter changed in the round trip");
    for (int d = 0; d < D; ++d)
      if (!same(q.positions[k][d], p.positions[k][d])) finding("a position changed in the round trip");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = fuzz::as_file(data, size);
  try {
    const nlohmann::json state = read_json_file(path);
    if (read_state_dimension(state, path.string()) == 2) round_trip<2>(state);
    else round_trip<3>(state);
  } catch (const InputError&) {
  }
  return 0;
}
