#pragma once
// The subcommands of the loosepack executable. Each registers its flags on a subcommand of
// app and returns it with the function that runs it (exit 0 success, 1 run failed); bad
// input is thrown as InputError and becomes exit 2 in main.
#include <functional>

#include <CLI/CLI.hpp>

namespace loosepack::cli {

struct Command {
  CLI::App* app;
  std::function<int()> run;
  // Threads when --threads is not given: 0 for every core.
  int default_threads = 0;
};

Command add_decompress(CLI::App& app);
Command add_minimise(CLI::App& app);
Command add_export(CLI::App& app);
Command add_convert(CLI::App& app);
Command add_random(CLI::App& app);
Command add_analyse(CLI::App& app);
Command add_shear(CLI::App& app);
Command add_compress(CLI::App& app);
Command add_bench(CLI::App& app);
Command add_sweep(CLI::App& app);
Command add_aggregate(CLI::App& app);

}  // namespace loosepack::cli
