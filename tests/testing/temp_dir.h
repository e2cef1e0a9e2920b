// A temporary directory removed (with its content) when the object goes out of scope.
#pragma once

#include <string>
#include <vector>

namespace bblib::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  // path() + "/" + name
  std::string File(const std::string& name) const;

 private:
  std::string path_;
};

// Reads a whole file (test helper; aborts the test process when it cannot).
std::string ReadFile(const std::string& path);
void WriteFile(const std::string& path, const std::string& content);

// The names of this process's threads (Linux /proc/self/task/*/comm), for tests that check the
// server names its threads.
std::vector<std::string> ThreadNames();

}  // namespace bblib::testing
