#pragma once
/// @file
/// Which Vantage produced a result, and where and when: its version and, where Vantage runs from
/// a git checkout, the commit; the host and the date (UTC). Recorded in every run's run.json
/// (recon) and per run of an experiment (runs/<id>/provenance.json), so a folder resumed across
/// upgrades says which runs came from which code.

#include <filesystem>
#include <string>

namespace vantage {

struct Provenance {
  std::string version = "unknown";  ///< vantage::version(), e.g. "0.1.0"
  /// `git rev-parse HEAD` of the checkout the running library lies in, with "-dirty" when tracked
  /// files differ from it; "unknown" when it does not lie in a Vantage checkout or git is missing.
  std::string commit = "unknown";
  std::string host = "unknown";     ///< this machine's host name (gethostname)
};

/// This process's Vantage and host (computed once: one `git` call, only if git is on PATH).
const Provenance& currentProvenance();

/// Now, UTC, ISO 8601 to the second: "2026-12-16T22:50:38Z".
std::string utcNowIso8601();

/// Writes run_dir/provenance.json with currentProvenance() (version and commit).
void writeProvenance(const std::filesystem::path& run_dir);

/// The provenance recorded in run_dir; "unknown" for what is not recorded there.
Provenance readProvenance(const std::filesystem::path& run_dir);

}  // namespace vantage
