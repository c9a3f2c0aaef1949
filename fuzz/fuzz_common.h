#pragma once
/// @file
/// Helpers of the fuzz targets: inputs as temporary files (the readers take paths), and the one
/// rule every target checks: bad input ends in vantage::Error, never another exception, a crash,
/// a hang or an allocation the input did not pay for.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace vantage::fuzz {

/// A file holding `size` bytes of `data`, named with `extension`, removed when it goes out of scope.
class TempFile {
 public:
  TempFile(const std::uint8_t* data, std::size_t size, const std::string& extension) {
    static int counter = 0;
    const char* dir = std::getenv("TMPDIR");
    path_ = std::filesystem::path(dir != nullptr ? dir : "/tmp") /
            ("vantage-fuzz-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + extension);
    std::ofstream out(path_, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace vantage::fuzz
