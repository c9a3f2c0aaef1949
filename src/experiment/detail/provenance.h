#pragma once
/// @file
/// Which Vantage produced a run: its version and, where Vantage runs from a git checkout, the
/// commit. Recorded per run (runs/<id>/provenance.json) by every executor, so a folder resumed
/// across upgrades says which runs came from which code.

#include <filesystem>
#include <string>

namespace vantage::experiment {

struct Provenance {
  std::string version = "unknown";  ///< vantage::version(), e.g. "0.1.0"
  /// `git rev-parse HEAD` of the checkout the running library lies in, with "-dirty" when tracked
  /// files differ from it; "unknown" when it does not lie in a Vantage checkout or git is missing.
  std::string commit = "unknown";
};

/// This process's Vantage (computed once: one `git` call, only if git is on PATH).
const Provenance& currentProvenance();

/// Writes run_dir/provenance.json with currentProvenance().
void writeProvenance(const std::filesystem::path& run_dir);

/// The provenance recorded in run_dir; "unknown" for what is not recorded there.
Provenance readProvenance(const std::filesystem::path& run_dir);

}  // namespace vantage::experiment
