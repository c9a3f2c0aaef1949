#include "vantage/core/provenance.h"

#include <dlfcn.h>
#include <unistd.h>

#include <array>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "vantage/core/atomic_file.h"
#include "vantage/core/paths.h"

namespace vantage {
namespace fs = std::filesystem;
namespace {

/// Single quotes for the shell.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// stdout of a shell command with its trailing newlines removed; "" when it fails.
std::string capture(const std::string& command) {
  std::FILE* p = ::popen(command.c_str(), "r");
  if (!p) return "";
  std::string out;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  if (::pclose(p) != 0) return "";
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

/// The folder this library was loaded from (nothing about the source tree is compiled in).
fs::path libraryDir() {
  Dl_info info{};
  if (::dladdr(reinterpret_cast<const void*>(&libraryDir), &info) == 0 || !info.dli_fname) return {};
  std::error_code ec;
  const fs::path p = fs::canonical(info.dli_fname, ec);
  return ec ? fs::path() : p.parent_path();
}

Provenance compute() {
  Provenance p;
  p.version = vantage::version();
  std::array<char, 256> name{};
  if (::gethostname(name.data(), name.size() - 1) == 0 && name[0] != '\0') p.host = name.data();
  const fs::path dir = libraryDir();
  if (dir.empty() || capture("command -v git >/dev/null 2>&1 && echo yes") != "yes") return p;
  const std::string git = "git -C " + quoted(dir.string()) + " ";
  const std::string top = capture(git + "rev-parse --show-toplevel 2>/dev/null");
  // Only Vantage's own checkout counts: a build or an install inside another repository does not.
  std::error_code ec;
  if (top.empty() || !fs::exists(fs::path(top) / "cmake" / "VantageConfig.cmake.in", ec)) return p;
  const std::string head = capture(git + "rev-parse HEAD 2>/dev/null");
  if (head.empty()) return p;
  const std::string changes = capture(git + "status --porcelain --untracked-files=no 2>/dev/null");
  p.commit = head + (changes.empty() ? "" : "-dirty");
  return p;
}

}  // namespace

std::string utcNowIso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);
  std::array<char, 32> buf{};
  std::strftime(buf.data(), buf.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buf.data();
}

const Provenance& currentProvenance() {
  static const Provenance p = compute();
  return p;
}

void writeProvenance(const fs::path& run_dir) {
  const Provenance& p = currentProvenance();
  const nlohmann::json j = {{"vantage_version", p.version}, {"vantage_commit", p.commit}};
  writeFileAtomic(run_dir / "provenance.json", j.dump() + "\n");
}

Provenance readProvenance(const fs::path& run_dir) {
  Provenance p;
  std::ifstream in(run_dir / "provenance.json");
  if (!in) return p;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return p;
  if (j.contains("vantage_version") && j["vantage_version"].is_string())
    p.version = j["vantage_version"].get<std::string>();
  if (j.contains("vantage_commit") && j["vantage_commit"].is_string())
    p.commit = j["vantage_commit"].get<std::string>();
  return p;
}

}  // namespace vantage
