// loosepack export: a state as extended XYZ for OVITO or ASE.
#include <string>

#include "commands.hpp"
#include "loosepack/io/state_json.hpp"
#include "loosepack/io/xyz.hpp"
#include "run_folder.hpp"

namespace loosepack::cli {

Command add_export(CLI::App& app) {
  auto input = std::make_shared<std::string>();
  auto xyz = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("export", "Write a state as extended XYZ (OVITO, ASE)");
  sub->add_option("state", *input, "Input state (loosepack-state/1 JSON)")->required();
  sub->add_option("--xyz", *xyz, "Output extended-XYZ file")->required();
  auto run_it = [input, xyz]() -> int {
    ensure_writable_file(*xyz, "--xyz");
    const auto state = read_json_file(*input);
    if (read_state_dimension(state, *input) == 2)
      write_xyz(*xyz, state_from_json<2>(state, *input));
    else
      write_xyz(*xyz, state_from_json<3>(state, *input));
    return 0;
  };
  return {sub, run_it};
}

}  // namespace loosepack::cli
