// squall — the CPU backend's run-time compile path, as its users (tests, tools) observe it.
//
// A SPIR-V module with no native code compiled in (no build-time translation registered for its
// hash) is translated to C++ when its shader is created, compiled by the system's C++ compiler
// into a shared object, loaded and registered; the shared object is kept in the device's
// pipeline-cache folder (rhi::DeviceDesc::pipelineCache) under the hash of its C++ source and of
// what it was compiled against, so a later process loads it without compiling.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace squall::backends::cpu {

// Process-wide counts since start (all devices).
struct JitStats {
  uint64_t compiles = 0;    // runs of the C++ compiler that produced a loaded module
  uint64_t cacheLoads = 0;  // modules loaded from a pipeline-cache entry, without compiling
  uint64_t rebuilt = 0;     // cache entries found corrupt or foreign, and compiled again
  uint64_t degraded = 0;    // compiles done in a temporary folder: the cache folder could not be written
  std::string lastNote;     // the last note printed (degraded cache folder), empty if none
};
JitStats jitStats();

// Compiles the modules among `shaders` that have neither a build-time translation nor a valid
// entry in `cacheFolder` (empty: the default) with one run of the compiler (its headers parsed
// once, not once per shader) into cache entries, so that creating them later only loads them.
// Returns how many it compiled; throws rhi::Error as Device::createShader would. Nothing when the
// folder cannot be written (they are then compiled one by one as they are created).
struct ShaderSource {
  std::string name;  // the name they will be created under (it is part of their translation)
  std::vector<uint32_t> words;
};
size_t precompileShaders(const std::vector<ShaderSource>& shaders, const std::string& cacheFolder = "");

// The pipeline-cache folder used when DeviceDesc::pipelineCache is empty:
// $XDG_CACHE_HOME/squall/cpu, else $HOME/.cache/squall/cpu (XDG Base Directory Specification).
std::string defaultPipelineCache();

}  // namespace squall::backends::cpu
