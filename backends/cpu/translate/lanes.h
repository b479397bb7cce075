// The CPU backend's lane emitter: one SPIR-V module -> lane-wide C++ (N invocations at once),
// beside the scalar translation (translate.cpp), for the modules it handles; see lanes.cpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace squall::cpu::translate {

struct LaneCode {
  // C++ for the module's namespace: `struct SquallLanes` and `kLanes` (a LaneEntries), or empty.
  std::string code;
  // Empty code: why the module runs scalar only (the construct, and where), e.g.
  // "barrier() (OpControlBarrier)"; the translation records it in the module.
  std::string scalarReason;
};

// Never throws for a module outside what it handles: that is a scalarReason.
LaneCode emitLanes(const std::vector<uint32_t>& words);

}  // namespace squall::cpu::translate
