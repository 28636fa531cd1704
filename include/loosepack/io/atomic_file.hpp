#pragma once
// Whole-file writes that never leave a half-written file behind: a reader sees either the
// old content or the new one, even if the run is killed mid-write.
#include <filesystem>
#include <string_view>

namespace loosepack {

// Writes content to a temporary file in the target's folder, fsyncs it and renames it over
// the target. The folder must exist. Throws InputError (naming the path) when the folder is
// missing, not a folder or not writable, or the target is a folder; RunError when the write
// itself fails (disk full, I/O error). The temporary file is removed on failure.
void write_file_atomically(const std::filesystem::path& target, std::string_view content);

// A SIGKILL during write_file_atomically leaves its temporary file (.NAME.tmp-PID-K) behind;
// removes those in dir whose process is gone (a live writer's are left alone).
void remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace loosepack
