// vantage: the command-line tool. It parses arguments and calls the library; no logic lives here.
#include <CLI/CLI.hpp>

#include <iostream>

#include "core/config.h"
#include "core/error.h"

namespace {

/// Loads --config (if given) over the defaults and applies every --set override.
vantage::Config effectiveConfig(const std::string& config_path, const std::vector<std::string>& overrides) {
  vantage::Config config = config_path.empty() ? vantage::Config{} : vantage::loadConfig(config_path);
  for (const auto& assignment : overrides) vantage::applyOverride(config, assignment);
  return config;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Vantage: next-best-view/state planning for 3-D object reconstruction"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vantage 0.1.0");

  std::string config_path;
  std::vector<std::string> overrides;
  auto* config_cmd = app.add_subcommand("config", "Print the effective configuration as YAML");
  config_cmd->add_option("--config", config_path, "YAML config file")->check(CLI::ExistingFile);
  config_cmd->add_option("--set", overrides, "Override one key: section.key=value");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*config_cmd) {
      std::cout << vantage::configToYaml(effectiveConfig(config_path, overrides));
    }
  } catch (const vantage::Error& e) {
    std::cerr << "vantage: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
