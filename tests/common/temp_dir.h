// Scratch folders of the test suites: one per test (TempDir, removed with the object) and one
// per test process (ProcessTempDir(), removed at exit). Both live under the system temp dir
// and carry the process id, so parallel ctest jobs never share one.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <system_error>

namespace sert::testutil {

// A fresh folder named after the running test, removed (with its contents) on destruction.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info != nullptr ? std::string(info->test_suite_name()) + "." + info->name()
                                       : std::string("sert");
    for (char& c : name) {
      if (c == '/' || c == ' ') c = '_';
    }
    path_ = std::filesystem::temp_directory_path() /
            ("sert_" + name + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  // The path of `name` inside the folder (not created).
  std::string Sub(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// This test process's scratch folder, created on first use and removed at exit.
inline const std::filesystem::path& ProcessTempDir() {
  struct Owned {
    std::filesystem::path dir;
    Owned()
        : dir(std::filesystem::path(::testing::TempDir()) /
              ("sert_test_" + std::to_string(::getpid()))) {
      std::filesystem::create_directories(dir);
    }
    ~Owned() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static const Owned owned;
  return owned.dir;
}

}  // namespace sert::testutil
