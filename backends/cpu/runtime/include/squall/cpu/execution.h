// squall CPU backend — running translated shaders: the backend's side of the runtime.
//
// Lockstep: invocations that must meet (a compute workgroup at barrier(), a fragment quad at a
// derivative) run as fibers of one Lockstep group on one thread; each runs until it reaches
// the meeting point, and the group resumes them all once every live one is there. The order in
// which the group runs its fibers is fixed, so the result does not depend on timing.
// Invocations of shaders that never meet run as a plain loop, with no fibers.
#pragma once

#include <squall/cpu/shader.h>

#include <mutex>
#include <string>
#include <vector>

namespace squall::cpu {

// What the backend's own checks found (its "validation layer"): out-of-bounds accesses,
// barriers not reached by every invocation. At most kMax messages are kept per take().
class Diagnostics {
 public:
  static constexpr size_t kMax = 16;
  bool enabled = false;
  void report(std::string message);
  std::vector<std::string> take();

 private:
  std::mutex mutex_;
  std::vector<std::string> messages_;
  size_t dropped_ = 0;
};

// The shader, bindings and diagnostics of the work the calling thread runs (thread-local).
class ExecutionScope {
 public:
  ExecutionScope(const ShaderModule& module, const Bindings& bindings, Diagnostics& diagnostics);
  ~ExecutionScope();
  ExecutionScope(const ExecutionScope&) = delete;
  ExecutionScope& operator=(const ExecutionScope&) = delete;
};

// Names the current invocation in diagnostics, e.g. ("global invocation", (70, 0, 0)). A helper
// invocation (a quad's lane outside the primitive, run for derivatives only) reports nothing:
// its accesses are not the program's.
void setInvocation(const char* kind, glm::ivec3 id, bool helper = false);

// Runs body(context, i) for i in [0, count) as fibers in lockstep (see above): a call of
// detail::barrier() inside body suspends the fiber until every live fiber of the group has
// called it (or returned; with reportDivergence, a barrier some invocations never reach is
// reported: it is for compute, not for quads, whose discarded lanes leave early).
void runLockstep(uint32_t count, void (*body)(void* context, uint32_t index), void* context,
                 bool reportDivergence = true);
// The index of the calling fiber in its lockstep group.
uint32_t lockstepIndex();

// Where a geometry shader's EmitVertex()/EndPrimitive() go on the calling thread (null: none).
struct GeometrySink {
  void (*emit)(void* context) = nullptr;
  void (*end)(void* context) = nullptr;
  void* context = nullptr;
};
void setGeometrySink(const GeometrySink* sink);

// The lane width SQUALL_CPU_LANES asks for: 1 (scalar only), 8 or 16 (the default); anything
// else throws, naming the variable.
uint32_t laneWidth();

// Compute: runs workgroups [first, first + count) (linear, x fastest) of a dispatch of
// `groups` workgroups.
void runWorkgroups(const ShaderModule& module, const Bindings& bindings, glm::uvec3 groups, uint32_t first,
                   uint32_t count, Diagnostics& diagnostics);

}  // namespace squall::cpu
