#include "run_folder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "loosepack/core/errors.hpp"

namespace loosepack::cli {

namespace {

// Creates and removes a file in folder: access() says yes to root even on /proc. Returns
// 0 or the errno of the failure.
int probe(const std::filesystem::path& folder) {
  const std::filesystem::path name =
      folder / fmt::format(".loosepack-probe-{}", static_cast<long>(::getpid()));
  const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return errno;
  ::close(fd);
  ::unlink(name.c_str());
  return 0;
}

}  // namespace

void ensure_writable_folder(const std::filesystem::path& folder) {
  std::error_code ec;
  const bool existed = std::filesystem::exists(folder, ec);
  std::filesystem::create_directories(folder, ec);
  if (ec || !std::filesystem::is_directory(folder))
    throw InputError(fmt::format("cannot create output folder '{}': {}", folder.string(),
                                 ec ? ec.message() : "a file of that name exists"));
  if (const int e = probe(folder); e != 0) {
    if (!existed) std::filesystem::remove(folder, ec);
    throw InputError(fmt::format("output folder '{}' is not writable ({})", folder.string(),
                                 std::strerror(e)));
  }
}

void ensure_writable_file(const std::filesystem::path& file, const std::string& flag) {
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : ".";
  std::error_code ec;
  if (file.filename().empty() || std::filesystem::is_directory(file, ec))
    throw InputError(fmt::format("{} {}: is a folder, expected a file name", flag, file.string()));
  if (!std::filesystem::is_directory(folder, ec))
    throw InputError(fmt::format("{} {}: folder '{}' does not exist", flag, file.string(),
                                 folder.string()));
  if (const int e = probe(folder); e != 0)
    throw InputError(fmt::format("{} {}: cannot create a file in '{}' ({})", flag,
                                 file.string(), folder.string(), std::strerror(e)));
}

std::filesystem::path fresh_folder(const std::filesystem::path& base) {
  if (!std::filesystem::exists(base)) return base;
  for (int k = 2;; ++k) {
    std::filesystem::path candidate = base.string() + fmt::format("-{}", k);
    if (!std::filesystem::exists(candidate)) return candidate;
  }
}

}  // namespace loosepack::cli
