#pragma once
// Output folders and files of runs: choosing, creating and checking them before any work,
// so that bad output paths are refused (exit 2) before anything is computed or written.
#include <filesystem>
#include <string>

namespace loosepack::cli {

// Creates folder (and parents) and checks that a file can be created in it; throws
// InputError naming it when either fails (a folder it created is removed again).
void ensure_writable_folder(const std::filesystem::path& folder);

// Checks that `file` can be written later: its folder exists and takes a new file (probed
// by creating and removing one), and it is not a folder. Throws InputError naming the
// flag and the path. Creates nothing that stays.
void ensure_writable_file(const std::filesystem::path& file, const std::string& flag);

// base, or base-2, base-3, ... : the first that does not exist yet.
std::filesystem::path fresh_folder(const std::filesystem::path& base);

}  // namespace loosepack::cli
