// Experiment specs (experiment/spec.h): parsed, checked for costs, resolved with --quick and
// expanded. base_config paths resolve against an empty folder.
#include "fuzz_common.h"
#include "vantage/core/error.h"
#include "vantage/experiment/spec.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1 << 16) return 0;
  static const std::filesystem::path base = std::filesystem::temp_directory_path() / "vantage-fuzz-spec-base";
  static const bool made = std::filesystem::create_directories(base) || true;
  (void)made;
  try {
    namespace ex = vantage::experiment;
    const ex::ExperimentSpec spec = ex::parseExperiment(vantage::fuzz::text(data, size), "fuzz.yaml", base);
    for (bool quick : {false, true}) {
      const ex::ExperimentSpec resolved = ex::resolveSpec(spec, quick);
      ex::checkExperimentCosts(resolved, false);
      (void)ex::expandRuns(resolved);
      (void)ex::specToYaml(resolved);
    }
  } catch (const vantage::Error&) {
  }
  return 0;
}
