#include "vantage/core/atomic_file.h"

#include <atomic>
#include <string>
#include <unistd.h>

#include "vantage/core/error.h"

namespace vantage {
namespace {

std::filesystem::path tempPathFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return tmp;
}

void ensureParent(const std::filesystem::path& path) {
  const auto parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(parent, ec);
  if (ec) throw Error("cannot create folder '" + parent.string() + "': " + ec.message());
}

void commit(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw Error("cannot write '" + path.string() + "': rename failed");
  }
}

}  // namespace

void writeStreamAtomic(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
  ensureParent(path);
  const auto tmp = tempPathFor(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write '" + path.string() + "': cannot open a file in that folder");
    try {
      write(out);
    } catch (...) {
      out.close();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw Error("cannot write '" + path.string() + "': write failed (disk full?)");
    }
  }
  commit(tmp, path);
}

void writeFileAtomic(const std::filesystem::path& path, std::string_view content) {
  writeStreamAtomic(path, [&](std::ostream& out) { out.write(content.data(), static_cast<std::streamsize>(content.size())); });
}

void writeViaTempFile(const std::filesystem::path& path,
                      const std::function<bool(const std::filesystem::path& tmp)>& write) {
  ensureParent(path);
  const auto tmp = tempPathFor(path);
  bool ok = false;
  try {
    ok = write(tmp);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  if (!ok) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error("cannot write '" + path.string() + "'");
  }
  commit(tmp, path);
}

}  // namespace vantage
