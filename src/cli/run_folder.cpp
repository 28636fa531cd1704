#include "run_folder.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include "loosepack/core/errors.hpp"

namespace loosepack::cli {

void ensure_writable_folder(const std::filesystem::path& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec || !std::filesystem::is_directory(folder))
    throw InputError(fmt::format("cannot create output folder '{}': {}", folder.string(),
                                 ec ? ec.message() : "a file of that name exists"));
  if (access(folder.c_str(), W_OK | X_OK) != 0)
    throw InputError(fmt::format("output folder '{}' is not writable", folder.string()));
}

std::filesystem::path fresh_folder(const std::filesystem::path& base) {
  if (!std::filesystem::exists(base)) return base;
  for (int k = 2;; ++k) {
    std::filesystem::path candidate = base.string() + fmt::format("-{}", k);
    if (!std::filesystem::exists(candidate)) return candidate;
  }
}

}  // namespace loosepack::cli
