// squall — the command line: `squall devices`, `squall conformance`.
#include "commands.h"

#include <squall/rhi/types.h>

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"squall: AC4-style lighting, weather and atmosphere on Vulkan, OpenGL and CPU backends"};
  app.require_subcommand(1);

  auto* devices = app.add_subcommand("devices", "List the backends built in, whether each can run here, and its capabilities");

  std::string backend, platform, only;
  bool noValidation = false;
  auto* conf = app.add_subcommand("conformance", "Run the backend conformance suite and print a table per backend");
  conf->add_option("--backend", backend, "Run on this backend only (default: every backend built in)");
  conf->add_option("--platform", platform, "The context platform of backends that have a choice (opengl: osmesa, egl)");
  conf->add_option("--case", only, "Run only the cases whose name contains this string");
  conf->add_flag("--no-validation", noValidation, "Run without the API validation layer");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*devices) return squall::cli::devices();
    if (*conf) return squall::cli::conformance(backend, platform, only, !noValidation);
  } catch (const std::exception& e) {
    std::cerr << "squall: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
