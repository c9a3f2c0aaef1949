#pragma once
/// @file
/// Scratch folders for tests: one fresh folder per call, removed with everything in it when the
/// test process ends, so a run of the suite leaves nothing behind in the temp folder. Set
/// VANTAGE_KEEP_TEST_DIRS=1 to keep them for a post-mortem.

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace vantage::test {

namespace detail {
/// The folders made by this process; removed at exit.
class TempDirRegistry {
 public:
  static TempDirRegistry& instance() {
    static TempDirRegistry registry;
    return registry;
  }
  void add(const std::filesystem::path& p) {
    const std::lock_guard<std::mutex> lock(mutex_);
    paths_.push_back(p);
  }
  TempDirRegistry(const TempDirRegistry&) = delete;
  TempDirRegistry& operator=(const TempDirRegistry&) = delete;
  ~TempDirRegistry() {
    if (::getpid() != owner_) return;  // a forked child leaving: the folders are its parent's
    const char* keep = std::getenv("VANTAGE_KEEP_TEST_DIRS");
    if (keep != nullptr && std::string(keep) != "0") return;
    for (const auto& p : paths_) {
      std::error_code ec;
      std::filesystem::remove_all(p, ec);
    }
  }

 private:
  TempDirRegistry() : owner_(::getpid()) {}
  pid_t owner_;
  std::mutex mutex_;
  std::vector<std::filesystem::path> paths_;
};
}  // namespace detail

/// A fresh, empty folder `prefix`_`name`_`pid` under the temp folder (CTest runs the tests of a
/// file in parallel processes, hence the process id), removed when the process ends.
inline std::filesystem::path tempDir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / (prefix + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  detail::TempDirRegistry::instance().add(d);
  return d;
}

}  // namespace vantage::test
