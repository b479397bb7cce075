// `squall bake`: the GI probes of a scene (techniques/gi), baked on any backend, whole or as
// shard i of N; `squall bake --merge` joins shards into the file one bake would have written.
#include <squall/techniques/gi.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <cstdio>
#include <iostream>
#ifdef SQUALL_MPI
#include <mpi.h>
#endif

#include "commands.h"
#include "frame_io.h"

namespace squall::cli {
namespace gi = techniques::gi;

namespace {

void parseShard(const std::string& text, uint32_t& shard, uint32_t& shards) {
  unsigned i = 0, n = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%u/%u%c", &i, &n, &tail) != 2 || n == 0 || i >= n)
    throw Error("--shard " + text + ": expected i/N with 0 <= i < N (e.g. 0/4)");
  shard = i, shards = n;
}

// "probes 1200/4800 [=======>          ] 35.2 probes/s, 1m 42s left", redrawn in place.
void progressBar(uint64_t done, uint64_t total, double seconds) {
  if (total == 0) return;
  const int width = 30, filled = int(width * done / total);
  const double rate = seconds > 0 ? done / seconds : 0;
  const double left = rate > 0 ? (total - done) / rate : 0;
  std::fprintf(stderr, "\rbake: probes %llu/%llu [%s%s] %.1f probes/s, %dm %02ds left ", (unsigned long long)done,
               (unsigned long long)total, std::string(filled, '=').c_str(), std::string(width - filled, ' ').c_str(), rate,
               int(left) / 60, int(left) % 60);
  if (done == total) std::fprintf(stderr, "\n");
}

}  // namespace

gi::ProbeFile bakeFile(const BakeArgs& a, const techniques::Scene& scene);

// The shard file a rank of an MPI bake writes beside the output (kept: a failed shard is re-run
// alone with --shard i/N and merged with the others).
std::string shardPath(const std::string& out, uint32_t i, uint32_t n) {
  return out + ".shard-" + std::to_string(i) + "-of-" + std::to_string(n);
}

#ifdef SQUALL_MPI
// Every rank of `mpirun -np N squall bake --mpi` bakes shard rank/N and writes it; rank 0
// gathers the shards' bytes (MPI_Gatherv), merges them with the same checks as --merge and
// writes the output: the bytes one process would have written.
int bakeMpi(const BakeArgs& a, const std::function<gi::ProbeFile(uint32_t, uint32_t)>& bakeShard) {
  MPI_Init(nullptr, nullptr);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  try {
    const gi::ProbeFile mine = bakeShard(uint32_t(rank), uint32_t(size));
    const std::vector<uint8_t> bytes = gi::encodeProbeFile(mine);
    gi::writeProbeFile(shardPath(a.out, rank, size), mine);
    const int count = int(bytes.size());
    std::vector<int> counts(size), offsets(size);
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<uint8_t> all;
    if (rank == 0) {
      for (int r = 1; r < size; ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
      all.resize(size_t(offsets[size - 1]) + counts[size - 1]);
    }
    MPI_Gatherv(bytes.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
    if (rank == 0) {
      std::vector<gi::ProbeFile> shards;
      std::vector<std::filesystem::path> names;
      for (int r = 0; r < size; ++r) {
        names.push_back("rank " + std::to_string(r) + " (" + shardPath(a.out, r, size) + ")");
        shards.push_back(gi::decodeProbeFile({all.begin() + offsets[r], all.begin() + offsets[r] + counts[r]}, names.back()));
      }
      gi::writeProbeFile(a.out, gi::mergeProbeFiles(shards, names));
      std::cout << "bake: merged the shards of " << size << " ranks into " << a.out << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "squall: error: rank " << rank << ": " << e.what() << "\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return 0;
}
#endif

int bake(const BakeArgs& a) {
  if (a.out.empty()) throw Error("bake: --out FILE is required");
  if (!a.merge.empty()) {
    const gi::ProbeFile merged = gi::mergeProbeFiles({a.merge.begin(), a.merge.end()});
    gi::writeProbeFile(a.out, merged);
    std::cout << "bake: merged " << a.merge.size() << " shards into " << a.out << "\n";
    return 0;
  }
  techniques::Scene scene = makeScene(a.scene, -1);
  if (a.mpi) {
#ifdef SQUALL_MPI
    if (a.shard != "0/1") throw Error("bake: --mpi takes its shard from the rank (drop --shard)");
    return bakeMpi(a, [&](uint32_t rank, uint32_t size) {
      BakeArgs one = a;
      one.mpi = false;
      one.shard = std::to_string(rank) + "/" + std::to_string(size);
      one.out.clear();
      return bakeFile(one, scene);
    });
#else
    throw Error("bake: --mpi: this squall was built without MPI (libopenmpi-dev was not found at configure time)");
#endif
  }
  const gi::ProbeFile file = bakeFile(a, scene);
  gi::writeProbeFile(a.out, file);
  std::cout << "bake: wrote " << a.out << "\n";
  return 0;
}

gi::ProbeFile bakeFile(const BakeArgs& a, const techniques::Scene& scene) {
  uint32_t shard = 0, shards = 1;
  parseShard(a.shard, shard, shards);
  const auto device = makeDevice(a.backend, a.platform, a.validation);
  const techniques::ResolvedTier tier = techniques::resolveTier(techniques::frameSchema(), a.tier, a.sets, device->caps());
  gi::BakeSettings settings = gi::bakeSettings(tier);
  settings.shard = shard, settings.shards = shards;
  settings.farPlane = float(a.farPlane);
  settings.shadowSize = a.shadowSize;
  if (a.faceSize) settings.faceSize = a.faceSize;

  const auto t0 = std::chrono::steady_clock::now();
  const gi::ProbeLayout layout = gi::placeProbes(scene, gi::placementSettings(tier));
  const double placeSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "bake: " << scene.name << " on " << device->info().backend << ": " << layout.bruteForce
            << " cells brute force, " << layout.walkable << " walkable, " << layout.placed << " placed";
  if (layout.layers > 1) std::cout << " and " << layout.above << " in " << layout.layers - 1 << " layers above";
  std::cout << " (" << layout.sectorsX
            << "x" << layout.sectorsZ << " sectors of 32 m; placement " << placeSeconds << " s); basis "
            << gi::toString(settings.basis) << ", " << gi::toString(settings.storage) << ", shard " << settings.shard << "/"
            << settings.shards << "\n";
  const auto t1 = std::chrono::steady_clock::now();
  settings.progress = [&](uint64_t done, uint64_t total) {
    progressBar(done, total, std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  };
  const gi::ProbeFile file = gi::bakeProbes(*device, scene, layout, settings);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  if (a.validation) {
    const std::vector<std::string> messages = device->takeMessages();
    for (const std::string& m : messages) std::cerr << "validation: " << m << "\n";
    if (!messages.empty()) throw Error("bake: " + std::to_string(messages.size()) + " validation messages (above)");
  }
  uint64_t baked = 0;
  for (size_t c = 0; c < file.layout.probeY.size(); ++c)
    baked += file.sectorPresent[file.layout.sectorOf(c)] && !std::isnan(layout.probeY[c]);
  std::cout << "bake: shard " << settings.shard << "/" << settings.shards << ": " << baked << " probes in " << seconds
            << " s (" << (seconds > 0 ? baked / seconds : 0) << " probes/s); " << file.layout.inside
            << " inside geometry left out\n";
  return file;
}

}  // namespace squall::cli
