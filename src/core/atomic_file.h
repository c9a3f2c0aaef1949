#pragma once
/// @file
/// Result files are written atomically: into a temporary file beside the target, then renamed,
/// so that a reader never sees a half-written result that looks whole.

#include <filesystem>
#include <fstream>
#include <functional>
#include <string_view>

namespace vantage {

/// Writes `content` to `path` atomically. Creates the parent folder. Throws vantage::Error
/// naming the path when it cannot be written.
void writeFileAtomic(const std::filesystem::path& path, std::string_view content);

/// Calls `write` with a binary stream on a temporary file beside `path`, then renames it to
/// `path`. If `write` throws or the stream fails, the temporary file is removed and nothing
/// appears at `path`.
void writeStreamAtomic(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// Calls `write` with the path of a temporary file beside `path` (for libraries that write files
/// themselves, such as OctoMap), then renames it to `path`. `write` returns false on failure.
void writeViaTempFile(const std::filesystem::path& path,
                      const std::function<bool(const std::filesystem::path& tmp)>& write);

}  // namespace vantage
