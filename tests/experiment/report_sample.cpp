// Writes a sample experiment (fake runs: 5 tree sizes x 3 seeds x 10 scans) with its tables and
// report into the folder given as the only argument; the browser test opens the report.
#include <iostream>

#include "vantage/experiment/report.h"
#include "vantage/experiment/runner.h"
#include "vantage/experiment/spec.h"
#include "fake_run.h"

int main(int argc, char** argv) {
  using namespace vantage::experiment;
  if (argc != 2) {
    std::cerr << "usage: experiment_report_sample OUT_DIR\n";
    return 2;
  }
  try {
    const auto spec = parseExperiment(
        "name: sample-tree-size\ndescription: fake runs for the report test\n"
        "base: {planner: {planner: ort}, utility: {metric: vuv}, recon: {max_scans: 10}}\n"
        "sweep: {planner.vertices: [2500, 5000, 10000, 20000, 40000]}\nseeds: [1, 2, 3]\n",
        "sample.yaml", ".");
    runExperiment(spec, argv[1], {2, false},
                  [](const vantage::Config& c, const std::filesystem::path& d) { fake::writeFakeRun(c, d); });
    writeReport(argv[1]);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
