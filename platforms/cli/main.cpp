// squall — the command line: `squall render`, `squall bench`, `squall tiers`, `squall devices`,
// `squall conformance`, `squall amber`.
#include "commands.h"

#include <squall/rhi/types.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"squall: AC4-style lighting, weather and atmosphere on Vulkan, OpenGL and CPU backends"};
  app.require_subcommand(1);

  auto* devices = app.add_subcommand("devices", "List the backends built in, whether each can run here, and its capabilities");

  std::string backend, platform, only;
  bool noValidation = false;
  auto* conf = app.add_subcommand("conformance", "Run the backend conformance suite and print a table per backend");
  conf->add_option("--backend", backend, "Run on this backend only (default: every backend built in)");
  conf->add_option("--platform", platform, "The context platform of backends that have a choice (squall devices lists them)");
  conf->add_option("--case", only, "Run only the cases whose name contains this string");
  conf->add_flag("--no-validation", noValidation, "Run without the API validation layer");

  std::vector<std::string> amberFiles;
  std::string amberBackend, amberPlatform;
  bool amberNoValidation = false;
  auto* amber = app.add_subcommand("amber", "Run AmberScript files (#!amber, the shader tests of Vulkan's CTS) on each backend");
  amber->add_option("files", amberFiles, "AmberScript files")->required();
  amber->add_option("--backend", amberBackend, "Run on this backend only (default: every backend built in)");
  amber->add_option("--platform", amberPlatform, "The context platform of backends that have a choice");
  amber->add_flag("--no-validation", amberNoValidation, "Run without the API validation layer");

  squall::cli::RenderArgs r;
  auto* render = app.add_subcommand("render", "Render a scene (default: the built-in harbour town) to an image");
  render->add_option("--backend", r.backend, "vulkan, opengl, cpu (default: the first that runs here)");
  render->add_option("--platform", r.platform, "The context platform of backends that have a choice");
  render->add_option("--tier", r.tier, "A built-in tier (squall tiers) or a tier file")->capture_default_str();
  render->add_option("--scene", r.scene, "A scene file (.toml) or a glTF (.gltf, .glb)");
  render->add_option("--time", r.time, "Hour of the day, 0-24 (default: the scene's)");
  render->add_option("--rain", r.rain, "Rain intensity 0-1 (default: the scene's weather)");
  render->add_option("--size", r.size, "WIDTHxHEIGHT")->capture_default_str();
  render->add_option("--out", r.out, "Output image: .png (tone mapped) or .exr (linear HDR)")->capture_default_str();
  render->add_option("--probes", r.probes, "A GI probe file (squall bake) in place of the scene's");
  render->add_option("--frames", r.frames, "Frames to render before the image is taken")->capture_default_str();
  render->add_option("--set", r.sets, "Override a tier value: pass.key=value (repeatable)");
  render->add_flag("--validation", r.validation, "Run with the API validation layer and print its messages");

  std::string tierName;
  std::vector<std::string> tierSets;
  auto* tiers = app.add_subcommand("tiers", "List the built-in tiers");
  auto* show = tiers->add_subcommand("show", "Print every resolved value of a tier on a device, and where it came from");
  show->add_option("name", tierName, "A built-in tier or a tier file")->required();
  show->add_option("--backend", backend, "Resolve against this backend's capabilities (default: the first that runs here)");
  show->add_option("--platform", platform, "The context platform of backends that have a choice");
  show->add_option("--set", tierSets, "Override a value: pass.key=value (repeatable)");

  squall::cli::BenchArgs b;
  auto* bench = app.add_subcommand("bench", "Per-pass time and memory of the frame, per backend and tier");
  bench->add_option("--backend", b.backends, "Backends to measure (repeatable; default: every one built in)");
  bench->add_option("--tier", b.tiers, "Tiers to measure (repeatable; default: the built-in tiers)");
  bench->add_option("--scene", b.scene, "A scene file or glTF (default: the built-in town)");
  bench->add_option("--time", b.time, "Hour of the day, 0-24");
  bench->add_option("--rain", b.rain, "Rain intensity 0-1 (default: the scene's weather)");
  bench->add_option("--size", b.size, "WIDTHxHEIGHT")->capture_default_str();
  bench->add_option("--frames", b.frames, "Frames measured (after one warm-up frame)")->capture_default_str();
  bench->add_flag("--no-timestamps", b.noTimestamps, "Measure the frame's wall time only: no per-pass timestamps");
  bench->add_option("--probes", b.probes, "A GI probe file (squall bake) in place of the scene's");
  bench->add_option("--set", b.sets, "Override a tier value: pass.key=value (repeatable)");
  bench->add_option("--json", b.json, "Also write the results to this JSON file");
  bench->add_option("--rain-draw", b.rainDrawCounts,
                    "Instead: the rain draw by geometry shader against manual instancing at these drop counts")
      ->delimiter(',');

  squall::cli::ReportArgs rep;
  auto* report = app.add_subcommand("report", "Speed against error: every tier trade-off's sweep against its ground truth");
  report->add_option("--backend", rep.backends, "Backends to measure (repeatable; default: every one built in)");
  report->add_option("--scene", rep.scene, "A scene file or glTF (default: the built-in town)");
  report->add_option("--size", rep.size, "WIDTHxHEIGHT")->capture_default_str();
  report->add_option("--sweep", rep.sweeps, "Sweeps to run (repeatable; default: all)");
  report->add_option("--frames", rep.frames, "Frames timed per point (after one warm-up frame)")->capture_default_str();
  report->add_option("--out", rep.out, "Folder for report.json, the plots and index.html")->required();

  squall::cli::BakeArgs bk;
  auto* bake = app.add_subcommand("bake", "Bake the GI probes of a scene (the sun's bounce at 8 hours, and the sky's light where the tier says gi.sky = probes), or merge shards");
  bake->add_option("--backend", bk.backend, "vulkan, opengl, cpu (default: the first that runs here)");
  bake->add_option("--platform", bk.platform, "The context platform of backends that have a choice");
  bake->add_option("--scene", bk.scene, "A scene file (.toml) or a glTF (default: the built-in town)");
  bake->add_option("--tier", bk.tier, "The tier whose gi.basis, gi.storage and gi.sky are baked")->capture_default_str();
  bake->add_option("--out", bk.out, "The probe file to write")->required();
  bake->add_option("--shard", bk.shard, "Bake only shard i of N (sectors whose index % N == i)")->capture_default_str();
  bake->add_option("--face-size", bk.faceSize, "Cube-map face resolution (texels; default: the tier's gi.face_size)");
  bake->add_option("--set", bk.sets, "Override a tier value: pass.key=value (repeatable)");
  bake->add_option("--far", bk.farPlane, "Cube-map far plane (m)")->capture_default_str();
  bake->add_option("--shadow-size", bk.shadowSize, "Texels along each side of a sector's sun shadow map")->capture_default_str();
  bake->add_option("--merge", bk.merge, "Shard files to merge into --out (instead of baking)");
  bake->add_flag("--mpi", bk.mpi, "Under mpirun: each rank bakes its shard, rank 0 merges them into --out");
  bake->add_flag("--validation", bk.validation, "Run with the API validation layer and print its messages");

  CLI11_PARSE(app, argc, argv);
  const int code = [&] {
    try {
      if (*devices) return squall::cli::devices();
      if (*conf) return squall::cli::conformance(backend, platform, only, !noValidation);
      if (*amber) return squall::cli::amber(amberFiles, amberBackend, amberPlatform, !amberNoValidation);
      if (*render) return squall::cli::render(r);
      if (*show) return squall::cli::tiersShow(tierName, backend, platform, tierSets);
      if (*tiers) return squall::cli::tiers();
      if (*bench) return squall::cli::bench(b);
      if (*report) return squall::cli::report(rep);
      if (*bake) return squall::cli::bake(bk);
    } catch (const std::exception& e) {
      std::cerr << "squall: error: " << e.what() << "\n";
      return 1;
    }
    return 0;
  }();
  // All output out before main returns: what runs at exit (LeakSanitizer's report, from an atexit
  // handler, before stdio's own flush) then follows it instead of landing in the middle of a line
  // (seen: cli.tiers_show_fallback under ASan once the table outgrew one stdout buffer).
  std::cout.flush();
  std::fflush(stdout);
  return code;
}
