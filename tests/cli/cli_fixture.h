// Runs the `bblib` binary of this build (BBLIB_BIN_DIR) for the end-to-end CLI tests, with its
// stdout and stderr captured in files of the test's temporary directory.
#pragma once

#include <string>

#include "tests/testing/temp_dir.h"

namespace bblib::testing {

// What one `bblib` run gave: its exit code (-1 when it did not exit normally), stdout, stderr.
struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

// Runs `bblib ARGS` (through the shell) with stdout and stderr captured in files of `dir`
// (stdout.txt and stderr.txt, overwritten by each run).
CliRun Bblib(const TempDir& dir, const std::string& args);

}  // namespace bblib::testing
