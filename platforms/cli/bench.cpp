// `squall bench`: per-pass time and memory of the frame, per backend and tier, as a table and
// as JSON. Device time comes from the backend's per-pass timestamps (wall clock on a backend
// whose "device" is the host); the frame's wall time is measured around submit and wait.
#include "commands.h"
#include "frame_io.h"

#include <squall/backends.h>
#include <squall/techniques/frame.h>
#include <squall/techniques/tiers.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>

namespace squall::cli {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int bench(const BenchArgs& a) {
  const techniques::RenderSize size = parseSize(a.size);
  if (a.frames < 1) throw Error("--frames " + std::to_string(a.frames) + ": at least one frame");
  const std::vector<std::string> backends = a.backends.empty() ? builtinBackends() : a.backends;
  const std::vector<std::string> tiers = a.tiers.empty() ? techniques::builtinTiers() : a.tiers;
  const techniques::Scene scene = makeScene(a.scene, a.time);

  nlohmann::json runs = nlohmann::json::array();
  std::printf("scene \"%s\", %ux%u, median of %d frames (after one warm-up frame)\n\n", scene.name.c_str(), size.width,
              size.height, a.frames);
  std::printf("%-8s %-12s %-18s %10s %10s\n", "backend", "tier", "pass", "ms", "MiB");
  for (const std::string& backend : backends) {
    std::unique_ptr<rhi::Device> device;
    try {
      device = makeDevice(backend, "", false);
    } catch (const Error& e) {
      if (!a.backends.empty()) throw;
      std::printf("%-8s (cannot run here: %s)\n", backend.c_str(), e.what());
      continue;
    }
    const bool timestamps = device->caps().timestamps;
    for (const std::string& tierName : tiers) {
      techniques::Renderer renderer(*device, scene,
                                    techniques::resolveTier(techniques::frameSchema(), tierName, a.sets, device->caps()),
                                    size);
      renderer.render(timestamps);  // warm-up: pipelines compiled, targets allocated
      std::map<std::string, std::vector<double>> passMs;
      std::vector<double> frameMs;
      for (int f = 0; f < a.frames; ++f) {
        const auto t0 = std::chrono::steady_clock::now();
        renderer.render(timestamps);
        frameMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        for (const auto& t : renderer.timings()) passMs[t.pass].push_back(t.ns * 1e-6);
      }
      nlohmann::json run{{"backend", backend}, {"device", device->info().deviceName}, {"tier", tierName},
                         {"width", size.width}, {"height", size.height}, {"frames", a.frames},
                         {"frame_wall_ms", median(frameMs)}, {"timestamps", timestamps},
                         {"allocated_bytes", renderer.graph().allocatedBytes()},
                         {"declared_bytes", renderer.graph().declaredBytes()}, {"scene_bytes", renderer.sceneBytes()}};
      nlohmann::json passes = nlohmann::json::array();
      for (const auto& p : renderer.graph().report()) {
        if (!p.scheduled) continue;
        const double ms = passMs.count(p.name) ? median(passMs[p.name]) : -1;
        passes.push_back({{"pass", p.name}, {"ms", ms}, {"created_bytes", p.createdBytes}});
        std::printf("%-8s %-12s %-18s %10s %10.2f\n", backend.c_str(), tierName.c_str(), p.name.c_str(),
                    ms < 0 ? "-" : (std::to_string(ms).substr(0, std::to_string(ms).find('.') + 3)).c_str(),
                    double(p.createdBytes) / (1 << 20));
      }
      run["passes"] = passes;
      std::printf("%-8s %-12s %-18s %10.2f %10.2f  (frame wall time; memory after aliasing)\n", backend.c_str(),
                  tierName.c_str(), "total", median(frameMs), double(renderer.graph().allocatedBytes()) / (1 << 20));
      runs.push_back(run);
    }
  }
  if (!a.json.empty()) {
    const std::filesystem::path path = a.json, tmp = path.string() + ".partial";
    {
      std::ofstream f(tmp);
      f << runs.dump(2) << "\n";
      if (!f) throw Error("--json " + a.json + ": cannot write");
    }
    std::filesystem::rename(tmp, path);
    std::printf("\nwrote %s\n", a.json.c_str());
  }
  return 0;
}

}  // namespace squall::cli
