#pragma once
// Atomic writes: outputs and checkpoints are written to a temporary sibling and renamed into
// place, so a crash or an error never leaves a half-written file under the final name.
#include <functional>
#include <ostream>
#include <string>

namespace troupe {

// Calls `write` with a stream on a temporary file next to `path`, then renames it to `path`.
// If `write` throws or the stream fails, the temporary file is removed and an Error names `path`.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// Same, for writers that need a file name (e.g. torch::save): `write` receives the temporary path.
void write_path_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

}  // namespace troupe
