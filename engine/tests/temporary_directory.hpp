#pragma once
// Temporary directories for tests under the system's temporary directory, each removed when the
// test process that made it exits: tests leave nothing in /tmp. A process whose tests failed
// keeps them and names them on stderr, for a look at what the failing run wrote. A forked child
// that exits (a death test's, a crash-guarded read's) is not their owner and removes nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

namespace arena::test {

class TemporaryDirectories {
 public:
  static TemporaryDirectories& instance() {
    static TemporaryDirectories directories;
    return directories;
  }
  // A new, empty directory /tmp/arena-test-<name>-<pid>-<n>, unique per process and call (ctest
  // runs test cases of one binary concurrently).
  std::filesystem::path make(const std::string& name) {
    const std::lock_guard lock(mutex_);
    const auto dir = std::filesystem::temp_directory_path() /
                     ("arena-test-" + name + "-" + std::to_string(owner_) + "-" + std::to_string(made_.size()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    made_.push_back(dir);
    return dir;
  }
  ~TemporaryDirectories() {
    if (getpid() != owner_) return;
    const bool failed = ::testing::UnitTest::GetInstance()->Failed();
    for (const auto& dir : made_) {
      std::error_code ignored;  // a test may have removed its directory itself
      if (failed)
        std::cerr << "kept for the failed test: " << dir.string() << "\n";
      else
        std::filesystem::remove_all(dir, ignored);
    }
  }

 private:
  TemporaryDirectories() = default;
  const pid_t owner_ = getpid();
  std::mutex mutex_;
  std::vector<std::filesystem::path> made_;
};

inline std::string temporary_directory(const std::string& name) {
  return TemporaryDirectories::instance().make(name).string();
}

}  // namespace arena::test
