// loosepack: jammed packings of frictional soft spheres and discs.
#include <cstdio>
#include <exception>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "loosepack/build_info.hpp"
#include "loosepack/core/errors.hpp"
#include "loosepack/core/parallel.hpp"

int main(int argc, char** argv) {
  CLI::App app{"loosepack: jammed packings of soft spheres (3D) and discs (2D)", "loosepack"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "loosepack " LOOSEPACK_VERSION " (" LOOSEPACK_COMMIT ")");
  const std::vector<loosepack::cli::Command> commands{
      loosepack::cli::add_decompress(app),
      loosepack::cli::add_minimise(app),
      loosepack::cli::add_export(app),
      loosepack::cli::add_convert(app),
      loosepack::cli::add_random(app),
      loosepack::cli::add_analyse(app),
      loosepack::cli::add_shear(app),
      loosepack::cli::add_compress(app),
      loosepack::cli::add_bench(app),
      loosepack::cli::add_sweep(app),
      loosepack::cli::add_aggregate(app),
  };
  int threads = 0;
  for (const auto& command : commands)
    command.app
        ->add_option("--threads", threads,
                     command.default_threads == 1
                         ? "Threads of each run (default 1: runs go in parallel)"
                         : "Threads (default: every core); results are the same for any count")
        ->check(CLI::Range(1, 4096));
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    // CLI11 says only "A subcommand is required" for a misspelt one; name it.
    if (app.get_subcommands().empty() && argc > 1 && argv[1][0] != '-')
      fmt::print(stderr, "loosepack: bad input: unknown subcommand '{}'\n", argv[1]);
    else
      fmt::print(stderr, "loosepack: bad input: {}\n", e.what());
    fmt::print(stderr, "see 'loosepack --help' or 'loosepack SUBCOMMAND --help'\n");
    return 2;
  }
  try {
    for (const auto& command : commands) {
      if (!command.app->parsed()) continue;
      const int fallback = command.default_threads > 0 ? command.default_threads
                                                       : loosepack::parallel::available_threads();
      loosepack::parallel::set_threads(threads > 0 ? threads : fallback);
      return command.run();
    }
    return 2;
  } catch (const loosepack::InputError& e) {
    fmt::print(stderr, "loosepack: bad input: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "loosepack: run failed: {}\n", e.what());
    return 1;
  }
}
