// Diagnostics, the thread-local execution state, and lockstep fibers.
//
// Fibers switch with a few instructions on x86-64 (squall_cpu_switch below: callee-saved
// registers, the stack pointer, MXCSR and the x87 control word), and with ucontext elsewhere.
// (Under ASan, ucontext would be slower still: its swapcontext interceptor clears the shadow of
// the whole target stack on every switch.)
// glibc's swapcontext also saves the signal mask, a system call per switch: a quad's texture()
// switches 8 times, which made derivative-heavy passes several times slower.
#include <squall/cpu/execution.h>

#include <sys/mman.h>
#include <ucontext.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/asan_interface.h>
#define SQUALL_ASAN_FIBERS 1
#endif
#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
#define SQUALL_TSAN_FIBERS 1
// A function TSan does not instrument at all, not even its entry and exit (GCC's no_sanitize
// does that; Clang's needs disable_sanitizer_instrumentation). See fiberEntry.
#if defined(__clang__)
#define SQUALL_TSAN_UNINSTRUMENTED __attribute__((disable_sanitizer_instrumentation))
#else
#define SQUALL_TSAN_UNINSTRUMENTED __attribute__((no_sanitize("thread")))
#endif
#else
#define SQUALL_TSAN_UNINSTRUMENTED
#endif

namespace squall::cpu {

// ---------------------------------------------------------------------------------------------
void Diagnostics::report(std::string message) {
  std::lock_guard lock(mutex_);
  if (messages_.size() < kMax)
    messages_.push_back(std::move(message));
  else
    ++dropped_;
}

std::vector<std::string> Diagnostics::take() {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out = std::move(messages_);
  messages_.clear();
  if (dropped_) out.push_back("squall-cpu-diagnostics: " + std::to_string(dropped_) + " more messages dropped");
  dropped_ = 0;
  return out;
}

// ---------------------------------------------------------------------------------------------
struct Lockstep;

namespace {

struct ThreadState {
  const ShaderModule* module = nullptr;
  const Bindings* bindings = nullptr;
  Diagnostics* diagnostics = nullptr;
  const char* invocationKind = "invocation";
  glm::ivec3 invocation{0};
  bool reportedOutOfBounds = false;
  bool helper = false;
  Lockstep* lockstep = nullptr;
  std::vector<std::byte> exchange;
};
thread_local ThreadState tl;

std::string describeInvocation() {
  const auto& i = tl.invocation;
  return std::string(tl.invocationKind) + " (" + std::to_string(i.x) + ", " + std::to_string(i.y) + ", " +
         std::to_string(i.z) + ")";
}

}  // namespace

ExecutionScope::ExecutionScope(const ShaderModule& module, const Bindings& bindings, Diagnostics& diagnostics) {
  tl.module = &module;
  tl.bindings = &bindings;
  tl.diagnostics = &diagnostics;
  tl.reportedOutOfBounds = false;
}

ExecutionScope::~ExecutionScope() {
  tl.module = nullptr;
  tl.bindings = nullptr;
  tl.diagnostics = nullptr;
}

void setInvocation(const char* kind, glm::ivec3 id, bool helper) {
  tl.invocationKind = kind;
  tl.invocation = id;
  tl.helper = helper;
}

namespace detail {

bool helperInvocation() { return tl.helper; }

size_t boundBytesFrom(const void* p) {
  const auto* b = static_cast<const std::byte*>(p);
  if (!tl.bindings) return 0;
  for (const auto& buf : tl.bindings->buffers)
    if (buf.data && b >= buf.data && b < buf.data + buf.size) return size_t(buf.data + buf.size - b);
  return 0;
}

void reportOutOfBounds(const char* what, const void* base, size_t index, size_t count) {
  if (!tl.diagnostics || !tl.diagnostics->enabled || tl.reportedOutOfBounds || tl.helper) return;
  tl.reportedOutOfBounds = true;  // one report per shader and thread per command: the first
  std::string resource = "a shader-local array";
  if (tl.bindings) {
    const auto* b = static_cast<const std::byte*>(base);
    for (uint32_t s = 0; s < Bindings::kSlots; ++s) {
      const auto& buf = tl.bindings->buffers[s];
      const auto& tex = tl.bindings->textures[s];
      if (buf.data && b >= buf.data && b <= buf.data + buf.size)
        resource = "buffer '" + std::string(buf.name) + "' (set " + std::to_string(s / rhi::kMaxBindingsPerSet) +
                   ", binding " + std::to_string(s % rhi::kMaxBindingsPerSet) + ")";
      else if (tex.texture && base == tex.texture)
        resource = "texture '" + std::string(tex.name) + "' (set " + std::to_string(s / rhi::kMaxBindingsPerSet) +
                   ", binding " + std::to_string(s % rhi::kMaxBindingsPerSet) + ")";
    }
  }
  tl.diagnostics->report("squall-cpu-out-of-bounds: shader '" + std::string(tl.module ? tl.module->name : "?") +
                         "', " + describeInvocation() + ": " + what + " index " + std::to_string(index) +
                         " outside [0, " + std::to_string(count) + ") of " + resource +
                         " (the read returned zero, the write was discarded)");
}

void* scratch(size_t bytes) {
  alignas(64) static thread_local std::byte buffer[1024];
  if (bytes > sizeof buffer) std::abort();  // no shader type is this large
  std::memset(buffer, 0, bytes);
  return buffer;
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Lockstep fibers.
namespace {

#if defined(SQUALL_ASAN_FIBERS)
constexpr size_t kStackBytes = 512 * 1024;  // ASan's redzones grow frames
#else
constexpr size_t kStackBytes = 128 * 1024;
#endif

struct Stack {
  void* base = nullptr;
#if defined(SQUALL_TSAN_FIBERS)
  // TSan's context for the fibers that run on this stack, made once and kept with the stack.
  // __tsan_create_fiber registers a thread and clears a whole ThreadState (about 770 KB in
  // GCC 12's TSan), and a fragment shader with derivatives runs a lockstep group of 4 per quad:
  // a context made and destroyed per group (as this code first did) cost about 2 ms a fiber,
  // nearly all of the TSan build's time (the 320x180 next-gen frame test had not finished after
  // 20 minutes; it takes 2.5 with this). One context per stack is as precise: a stack's fibers
  // run one after another on its thread, every switch between a fiber and the scheduler
  // synchronizes (flags 0), and fiberEntry keeps the context's shadow call stack from growing
  // from one group to the next.
  void* tsan = nullptr;
#endif
  Stack() {
    base = mmap(nullptr, kStackBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (base == MAP_FAILED) throw Error("cpu backend: cannot map a fiber stack");
#if defined(SQUALL_TSAN_FIBERS)
    tsan = __tsan_create_fiber(0);
#endif
  }
  ~Stack() {
#if defined(SQUALL_TSAN_FIBERS)
    __tsan_destroy_fiber(tsan);  // never the running one: stacks go with their thread
#endif
    munmap(base, kStackBytes);
  }
  Stack(const Stack&) = delete;
  Stack& operator=(const Stack&) = delete;
};

enum class FiberState : uint8_t { Ready, AtBarrier, Done };

#if defined(__x86_64__)
#define SQUALL_ASM_FIBERS 1
// squall_cpu_switch(&from, to): saves the caller's context on its stack and its stack pointer in
// *from, then resumes the context whose stack pointer is `to`.
extern "C" void squall_cpu_switch(void** from, void* to);
asm(R"(
  .text
  .globl squall_cpu_switch
  .type squall_cpu_switch, @function
squall_cpu_switch:
  pushq %rbp
  pushq %rbx
  pushq %r12
  pushq %r13
  pushq %r14
  pushq %r15
  subq $8, %rsp
  stmxcsr (%rsp)
  fnstcw 4(%rsp)
  movq %rsp, (%rdi)
  movq %rsi, %rsp
  ldmxcsr (%rsp)
  fldcw 4(%rsp)
  addq $8, %rsp
  popq %r15
  popq %r14
  popq %r13
  popq %r12
  popq %rbx
  popq %rbp
  ret
  .size squall_cpu_switch, .-squall_cpu_switch
  .section .note.GNU-stack,"",@progbits
  .text
)");
struct Context {
  void* sp = nullptr;
};
#else
struct Context {
  ucontext_t uc{};
};
#endif

struct Fiber {
  Context context;
  FiberState state = FiberState::Ready;
  // The invocation the fiber runs, for diagnostics (the thread's label is the running fiber's).
  const char* kind = nullptr;
  glm::ivec3 id{0};
  bool helper = false;
#if defined(SQUALL_ASAN_FIBERS)
  void* fakeStack = nullptr;
#endif
#if defined(SQUALL_TSAN_FIBERS)
  void* tsan = nullptr;  // its stack's (Stack::tsan)
#endif
};

}  // namespace

struct Lockstep {
  Context scheduler;
  std::vector<Fiber> fibers;
  uint32_t current = 0;
  void (*body)(void*, uint32_t) = nullptr;
  void* context = nullptr;
  std::exception_ptr error;
#if defined(SQUALL_ASAN_FIBERS)
  const void* schedulerStack = nullptr;
  size_t schedulerStackSize = 0;
  void* schedulerFake = nullptr;
#endif
#if defined(SQUALL_TSAN_FIBERS)
  void* schedulerTsan = nullptr;
#endif

  // From a fiber to the scheduler. (Out of line: swapcontext returns twice, which would make
  // the callers' locals "clobbered".) Not instrumented by TSan: a finished fiber never returns
  // from it (see fiberEntry).
  __attribute__((noinline)) SQUALL_TSAN_UNINSTRUMENTED void yield(bool finished) {
    Fiber& f = fibers[current];
    (void)finished;
    f.kind = tl.invocationKind;
    f.id = tl.invocation;
    f.helper = tl.helper;
#if defined(SQUALL_ASAN_FIBERS)
    __sanitizer_start_switch_fiber(finished ? nullptr : &f.fakeStack, schedulerStack, schedulerStackSize);
#endif
#if defined(SQUALL_TSAN_FIBERS)
    __tsan_switch_to_fiber(schedulerTsan, 0);
#endif
#if defined(SQUALL_ASM_FIBERS)
    squall_cpu_switch(&f.context.sp, scheduler.sp);
#else
    swapcontext(&f.context.uc, &scheduler.uc);
#endif
#if defined(SQUALL_ASAN_FIBERS)
    __sanitizer_finish_switch_fiber(f.fakeStack, &schedulerStack, &schedulerStackSize);
#endif
  }

  // From the scheduler into fiber i.
  __attribute__((noinline)) void resume(uint32_t i, std::vector<std::unique_ptr<Stack>>& stacks) {
    current = i;
    Fiber& f = fibers[i];
    if (f.kind) setInvocation(f.kind, f.id, f.helper);
#if defined(SQUALL_ASAN_FIBERS)
    __sanitizer_start_switch_fiber(&schedulerFake, stacks[i]->base, kStackBytes);
#else
    (void)stacks;
#endif
#if defined(SQUALL_TSAN_FIBERS)
    __tsan_switch_to_fiber(f.tsan, 0);
#endif
#if defined(SQUALL_ASM_FIBERS)
    squall_cpu_switch(&scheduler.sp, f.context.sp);
#else
    swapcontext(&scheduler.uc, &f.context.uc);
#endif
#if defined(SQUALL_ASAN_FIBERS)
    __sanitizer_finish_switch_fiber(schedulerFake, nullptr, nullptr);
#endif
  }
};

namespace {

thread_local std::vector<std::unique_ptr<Stack>> tlStacks;  // reused by every group on the thread

// A fiber's first frame, which never returns: the fiber's last act is yield(true), and the
// stack is prepared afresh for the next group. Under TSan neither this function nor yield is
// instrumented, so that the frames they would push stay off the shadow call stack of the TSan
// context, which is reused by every group on this stack (it would grow by two frames a group
// and overflow TSan's fixed-size shadow stack); what they touch is the group's own state on
// this thread. The body, where the shader runs, is instrumented as everywhere.
SQUALL_TSAN_UNINSTRUMENTED void fiberEntry() {
  Lockstep& g = *tl.lockstep;
#if defined(SQUALL_ASAN_FIBERS)
  __sanitizer_finish_switch_fiber(nullptr, &g.schedulerStack, &g.schedulerStackSize);
#endif
  const uint32_t index = g.current;
  try {
    g.body(g.context, index);
  } catch (...) {
    if (!g.error) g.error = std::current_exception();
  }
  g.fibers[index].state = FiberState::Done;
  g.yield(true);  // never resumed
}

// Out of line: getcontext returns twice (see Lockstep::yield).
__attribute__((noinline)) void prepareFiber(Fiber& f, Stack& stack) {
#if defined(SQUALL_ASAN_FIBERS)
  // A reused stack keeps the poisoned redzones of the frames its last fiber left by switching
  // away (never unwound): clear them.
  __asan_unpoison_memory_region(stack.base, kStackBytes);
#endif
#if defined(SQUALL_ASM_FIBERS)
  // The new stack as squall_cpu_switch leaves one: its restore area (MXCSR and x87 control word
  // as the caller has them, six zeroed registers), then fiberEntry as the return address, above
  // it a null "return address" so that fiberEntry starts with the stack aligned as after a call.
  auto* top = reinterpret_cast<uint64_t*>(static_cast<std::byte*>(stack.base) + kStackBytes);
  uint64_t* sp = top - 9;
  std::memset(sp, 0, 9 * sizeof(uint64_t));
  uint32_t mxcsr;
  uint16_t fpucw;
  asm volatile("stmxcsr %0" : "=m"(mxcsr));
  asm volatile("fnstcw %0" : "=m"(fpucw));
  std::memcpy(sp, &mxcsr, 4);
  std::memcpy(reinterpret_cast<std::byte*>(sp) + 4, &fpucw, 2);
  sp[7] = reinterpret_cast<uint64_t>(&fiberEntry);
  f.context.sp = sp;
#else
  getcontext(&f.context.uc);
  f.context.uc.uc_stack.ss_sp = stack.base;
  f.context.uc.uc_stack.ss_size = kStackBytes;
  f.context.uc.uc_link = nullptr;
  makecontext(&f.context.uc, fiberEntry, 0);
#endif
#if defined(SQUALL_TSAN_FIBERS)
  f.tsan = stack.tsan;
#endif
}

}  // namespace

uint32_t lockstepIndex() { return tl.lockstep ? tl.lockstep->current : 0; }

void runLockstep(uint32_t count, void (*body)(void*, uint32_t), void* context, bool reportDivergence) {
  if (tl.lockstep) throw Error("cpu backend: nested lockstep groups");
  Lockstep g;
  g.body = body;
  g.context = context;
  g.fibers.resize(count);
  while (tlStacks.size() < count) tlStacks.push_back(std::make_unique<Stack>());
  for (uint32_t i = 0; i < count; ++i) prepareFiber(g.fibers[i], *tlStacks[i]);
#if defined(SQUALL_TSAN_FIBERS)
  g.schedulerTsan = __tsan_get_current_fiber();
#endif
  tl.lockstep = &g;
  for (;;) {
    uint32_t done = 0, waiting = 0;
    for (uint32_t i = 0; i < count; ++i) {
      if (g.fibers[i].state == FiberState::Ready) g.resume(i, tlStacks);
      (g.fibers[i].state == FiberState::Done ? done : waiting) += 1;
    }
    if (waiting == 0) break;
    if (done > 0 && reportDivergence && tl.diagnostics && tl.diagnostics->enabled)
      tl.diagnostics->report("squall-cpu-barrier: shader '" + std::string(tl.module ? tl.module->name : "?") + "': " +
                             std::to_string(waiting) + " of " + std::to_string(count) +
                             " invocations wait at a barrier that the others returned without reaching "
                             "(barrier() in non-uniform control flow); they were released");
    for (auto& f : g.fibers)
      if (f.state == FiberState::AtBarrier) f.state = FiberState::Ready;
  }
  tl.lockstep = nullptr;
  if (g.error) std::rethrow_exception(g.error);
}

namespace detail {

void barrier() {
  Lockstep* g = tl.lockstep;
  if (!g) return;  // a group of one: nothing to wait for
  g->fibers[g->current].state = FiberState::AtBarrier;
  g->yield(false);
}

void quadExchange(const void* mine, void* all, size_t bytes, uint32_t& lane) {
  lane = lockstepIndex() & 3u;
  if (!tl.lockstep) {  // not in a quad: every lane is this one
    for (uint32_t i = 0; i < 4; ++i) std::memcpy(static_cast<std::byte*>(all) + i * bytes, mine, bytes);
    return;
  }
  if (tl.exchange.size() < 4 * bytes) tl.exchange.resize(4 * bytes);
  std::memcpy(tl.exchange.data() + lane * bytes, mine, bytes);
  barrier();
  std::memcpy(all, tl.exchange.data(), 4 * bytes);
  barrier();
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Compute workgroups.
namespace {

struct Workgroup {
  const ShaderModule* module;
  const Bindings* bindings;
  glm::uvec3 group, groups;
  void* shared;
  std::byte* invocations;
  size_t stride;
};

void runInvocation(const Workgroup& w, uint32_t index, void* at) {
  const ShaderModule& m = *w.module;
  m.construct(at, *w.bindings, w.shared);
  ComputeInvocation& c = *m.compute(at);
  const glm::uvec3 size(m.workgroupSize[0], m.workgroupSize[1], m.workgroupSize[2]);
  const glm::uvec3 local(index % size.x, (index / size.x) % size.y, index / (size.x * size.y));
  c.gl_LocalInvocationID = local;
  c.gl_LocalInvocationIndex = index;
  c.gl_WorkGroupID = w.group;
  c.gl_NumWorkGroups = w.groups;
  c.gl_WorkGroupSize = size;
  c.gl_GlobalInvocationID = w.group * size + local;
  setInvocation("global invocation", glm::ivec3(c.gl_GlobalInvocationID));
  try {
    m.main(at);
  } catch (...) {
    m.destroy(at);
    throw;
  }
  m.destroy(at);
}

}  // namespace

uint32_t laneWidth() {
  const char* e = std::getenv("SQUALL_CPU_LANES");
  // 16 by default: faster than 8 on the benchmark's compute pass in both runs measured side by
  // side (README, "The CPU backend against lavapipe"); 4 SSE registers a value on baseline x86-64.
  if (!e || !*e) return 16;
  const int w = std::atoi(e);
  if (w != 1 && w != 8 && w != 16)
    throw Error("cpu backend: SQUALL_CPU_LANES='" + std::string(e) + "': 1 (scalar), 8 or 16 lanes");
  return uint32_t(w);
}

void runWorkgroups(const ShaderModule& m, const Bindings& bindings, glm::uvec3 groups, uint32_t first, uint32_t count,
                   Diagnostics& diagnostics) {
  ExecutionScope scope(m, bindings, diagnostics);
  const uint32_t n = m.workgroupSize[0] * m.workgroupSize[1] * m.workgroupSize[2];
  // Lane-wide: a workgroup's invocations in batches of `width` (the tail batch masked), when the
  // translator emitted a lane variant (never for barrier(): lanes.cpp refuses it).
  const uint32_t width = laneWidth();
  const LaneEntries::Compute lanes = m.lanes && !m.usesBarrier
                                         ? (width == 16 ? m.lanes->compute16 : width == 8 ? m.lanes->compute8 : nullptr)
                                         : nullptr;
  if (lanes) {
    const glm::uvec3 size(m.workgroupSize[0], m.workgroupSize[1], m.workgroupSize[2]);
    for (uint32_t g = first; g < first + count; ++g) {
      const glm::uvec3 group(g % groups.x, (g / groups.x) % groups.y, g / (groups.x * groups.y));
      for (uint32_t i = 0; i < n; i += width) lanes(bindings, group, groups, size, i, std::min(width, n - i));
    }
    return;
  }
  const size_t stride = (m.invocationBytes + m.invocationAlign - 1) / m.invocationAlign * m.invocationAlign;
  // Shared memory starts zeroed in every workgroup (undefined in GLSL; zero keeps runs identical).
  std::vector<std::max_align_t> shared((m.sharedBytes + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t) + 1);
  std::vector<std::max_align_t> storage(((m.usesBarrier ? n : 1) * stride) / sizeof(std::max_align_t) + 1);
  Workgroup w{&m, &bindings, {}, groups, shared.data(), reinterpret_cast<std::byte*>(storage.data()), stride};
  for (uint32_t g = first; g < first + count; ++g) {
    w.group = glm::uvec3(g % groups.x, (g / groups.x) % groups.y, g / (groups.x * groups.y));
    std::memset(shared.data(), 0, shared.size() * sizeof(std::max_align_t));
    if (!m.usesBarrier) {
      for (uint32_t i = 0; i < n; ++i) runInvocation(w, i, w.invocations);
    } else {
      runLockstep(n,
                  [](void* context, uint32_t i) {
                    const Workgroup& wg = *static_cast<const Workgroup*>(context);
                    runInvocation(wg, i, wg.invocations + i * wg.stride);
                  },
                  &w);
    }
  }
}

}  // namespace squall::cpu

namespace squall::cpu {
namespace {
thread_local const GeometrySink* tlSink = nullptr;
}
void setGeometrySink(const GeometrySink* sink) { tlSink = sink; }
namespace detail {
void emitVertex() {
  if (!tlSink) throw Error("cpu backend: EmitVertex() outside a geometry shader");
  tlSink->emit(tlSink->context);
}
void endPrimitive() {
  if (!tlSink) throw Error("cpu backend: EndPrimitive() outside a geometry shader");
  tlSink->end(tlSink->context);
}
}  // namespace detail
}  // namespace squall::cpu
