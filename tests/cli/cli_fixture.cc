#include "tests/cli/cli_fixture.h"

#include <sys/wait.h>

#include <cstdlib>

namespace bblib::testing {

CliRun Bblib(const TempDir& dir, const std::string& args) {
  std::string out_file = dir.File("stdout.txt"), err_file = dir.File("stderr.txt");
  std::string command = std::string(BBLIB_BIN_DIR) + "/bblib " + args + " >" + out_file + " 2>" +
                        err_file;
  int raw = std::system(command.c_str());
  CliRun run;
  run.code = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  run.out = ReadFile(out_file);
  run.err = ReadFile(err_file);
  return run;
}

}  // namespace bblib::testing
