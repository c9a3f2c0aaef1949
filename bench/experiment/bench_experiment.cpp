// The planning benchmark (experiment/benchmark.h): prints the table, writes the JSON.
//   ./build/bench/experiment/vantage_bench_experiment [--quick] [--json FILE] [--threads N]
//       [--vertices K1,K2,...] [--full K1,...] [--repeats N] [--full-repeats N] [--scans N]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "vantage/core/error.h"
#include "vantage/experiment/benchmark.h"

namespace {
std::vector<int> parseList(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stoi(item));
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  vantage::experiment::BenchOptions opt;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--quick") opt.quick = true;
    else if (a == "--json") json_path = next();
    else if (a == "--threads") opt.threads = std::stoi(next());
    else if (a == "--vertices") opt.vertices = parseList(next());
    else if (a == "--full") opt.full_rays_vertices = parseList(next());
    else if (a == "--repeats") opt.repeats = std::stoi(next());
    else if (a == "--full-repeats") opt.full_rays_repeats = std::stoi(next());
    else if (a == "--scans") opt.planned_scans = std::stoi(next());
    else if (a == "--setup-vertices") opt.setup_vertices = std::stoi(next());
    else if (a == "--views") opt.views = std::stoi(next());
    else {
      std::cerr << "unknown argument '" << a << "'\n";
      return 2;
    }
  }
  try {
    const auto report = vantage::experiment::runBenchmark(opt);
    std::cout << vantage::experiment::benchReportTable(report);
    if (!json_path.empty()) std::ofstream(json_path) << vantage::experiment::benchReportJson(report);
  } catch (const vantage::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
