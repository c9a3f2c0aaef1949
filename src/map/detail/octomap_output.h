#pragma once
/// @file
/// OctoMap's reading and writing code prints progress to the standard streams whatever the
/// caller wants (" done.", "Reading octree type OcTree", "Done (N nodes)"; liboctomap is built
/// with its debug output on, part through std::cerr, part through fprintf(stderr)). Its calls are
/// wrapped in a capture so that only Vantage's own output reaches the user.

#include <mutex>
#include <string>

namespace vantage::map::detail {

/// While alive, file descriptors 1 and 2 (so std::cout, std::cerr, printf and fprintf alike)
/// write to temporary files. Captures are serialised by one process-wide mutex. The destructor
/// restores both descriptors, also when the wrapped call throws, and writes through what was
/// captured except OctoMap's progress lines: text another thread printed meanwhile is delayed,
/// never lost. If a descriptor cannot be diverted, it is left as it is.
class OctomapOutputCapture {
 public:
  OctomapOutputCapture();
  ~OctomapOutputCapture();
  OctomapOutputCapture(const OctomapOutputCapture&) = delete;
  OctomapOutputCapture& operator=(const OctomapOutputCapture&) = delete;

  /// Ends the capture now and returns what was written to stderr, less OctoMap's progress lines
  /// (its warnings and errors, for the caller's error message); that text is then not written
  /// through. Later calls return "".
  [[nodiscard]] std::string takeMessages();

 private:
  struct Diverted {
    int fd = -1;     ///< the descriptor diverted (1 or 2)
    int saved = -1;  ///< a duplicate of the original, -1 if not diverted
    int file = -1;   ///< the temporary file it writes to
  };
  void divert(Diverted& d, int fd);
  static std::string restore(Diverted& d);

  std::unique_lock<std::mutex> lock_;
  Diverted out_, err_;
  bool done_ = false;
};

/// `text` without OctoMap's progress lines (the ones its reading and writing code prints).
[[nodiscard]] std::string withoutOctomapProgress(const std::string& text);

/// Runs `f()` (an OctoMap read or write) inside an OctomapOutputCapture and returns what it
/// returns. What it printed to stderr besides its progress lines goes to `*messages`, for the
/// caller to put in an error message or pass to writeThrough(); with `messages` null it is
/// written through at once.
template <class F>
auto quietOctomap(F&& f, std::string* messages = nullptr) {
  OctomapOutputCapture capture;
  auto result = f();
  if (messages) *messages = capture.takeMessages();
  return result;
}

/// Writes `messages` (from quietOctomap) to stderr as they were, when they make no error message.
void writeThrough(const std::string& messages);

/// ": OctoMap said: ..." with `messages` on one line, or "" when there are none: the tail of an
/// error message about a failed OctoMap read or write.
[[nodiscard]] std::string octomapSaid(const std::string& messages);

}  // namespace vantage::map::detail
