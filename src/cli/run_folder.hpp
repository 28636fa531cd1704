#pragma once
// Output folders of runs: choosing, creating and checking them.
#include <filesystem>
#include <string>

namespace loosepack::cli {

// Creates folder (and parents); throws InputError naming it when that fails or it is not
// writable.
void ensure_writable_folder(const std::filesystem::path& folder);

// base, or base-2, base-3, ... : the first that does not exist yet.
std::filesystem::path fresh_folder(const std::filesystem::path& base);

}  // namespace loosepack::cli
