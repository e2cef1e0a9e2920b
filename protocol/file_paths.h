// Internal to protocol/: file names and reading for imports (referenced files resolve next to
// the importing file). Thread-safe.
#pragma once

#include <string>

#include "core/status.h"

namespace bblib::protocol {

// A file's name without directory and last extension ("a/topology_0.yml" -> "topology_0").
std::string FileStem(const std::string& path);
// The directory part of a path ("" for none), and a path resolved against a directory.
std::string DirName(const std::string& path);
std::string JoinPath(const std::string& dir, const std::string& file);
// Reads a whole file; kNotFound naming it when it cannot be read.
Result<std::string> ReadTextFile(const std::string& path);

}  // namespace bblib::protocol
