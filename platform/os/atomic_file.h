// Replacing a file so that a crash or power loss at any moment leaves either the old content or the new one,
// never a mix or nothing: write a temporary file beside it, fsync it, rename it over the old one, and fsync
// the folder so that the rename itself is on disk (without that last step, a power cut can bring back the old
// name pointing at nothing after the journal replays).
#pragma once

#include <string>
#include <string_view>

namespace fdvr {

// Throws InputError naming `path` and `what` (e.g. "the state file") when any step fails; the temporary file
// is removed then and the old file is untouched.
void write_file_atomic(const std::string& path, std::string_view content, const std::string& what);

}  // namespace fdvr
