// The rhi's own cost against raw OpenGL: the same context (an "opengl" device, GL 4.5 core on
// OSMesa or EGL) and the same program text, driven once through squall's rhi (validation, hazard
// tracking, the OpenGL backend) and once through GL calls written by hand.
//
//   Draws/N             N draws of one small triangle into a 64x64 RGBA8 framebuffer, then a
//                       fence wait (rhi: submit + wait; raw: glFenceSync + glClientWaitSync with
//                       GL_SYNC_FLUSH_COMMANDS_BIT, which is what the backend's submit + wait do)
//   Dispatches/N        N dependent 1x1x1 dispatches with a push constant each, then a fence wait
//   Draws_*Timestamps/N Draws with a timestamp query at the start and end of the pass (the rhi's
//                       per-pass timestamps; raw: two glQueryCounter and their results)
//   RecordDraws_Rhi/N   recording only (the rhi's CommandList). GL has nothing to compare it
//                       with: raw GL calls execute as they are made, and the rhi makes its GL
//                       calls at submit, so they are part of Draws_Rhi.
//
// The raw side compiles the GLSL the backend generates for the same SPIR-V
// (backends::opengl::glsl, SPIRV-Cross), and does by hand what the backend does:
//   * push constants are a uniform block at binding 0 ("sq_push"), streamed through a ring
//     buffer: glBufferSubData into the next aligned slot + glBindBufferRange per dispatch;
//   * each dependent dispatch is preceded by the glMemoryBarrier the rhi's hazard tracking
//     places there (shader write -> shader read/write: the bits of gl_encoder.cpp);
//   * the framebuffer is cleared at the start of the pass (the render pass's LoadOp::Clear).
// A hand-written GL program keeps its framebuffer object; the backend makes one per pass (GL
// framebuffers cannot be shared between contexts, and the attachments change per pass): that is
// part of what is measured, amortised over N.
//
// Each is reported as items_per_second (draws or dispatches per second), from wall-clock time
// (Mesa's llvmpipe executes on its own threads). Debug output (validation) is off. Run:
//   squall_bench_rhi_overhead_gl --benchmark_min_time=0.3 --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
#include <squall/backends.h>
#include <squall/backends/opengl_native.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>

#include "rhi_side.h"

#include <benchmark/benchmark.h>

#define GL_GLEXT_PROTOTYPES 1  // only for decltype of the entry points below; nothing links them
#include <GL/glcorearb.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>


namespace {

using namespace squall;
using namespace squall::bench;

constexpr GLsizeiptr kPushRingSize = 1 << 20;  // as the backend's (gl_driver.cpp)
// What the backend's barrier() issues for shader write -> shader read | write (gl_encoder.cpp).
constexpr GLbitfield kShaderBarrier =
    GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT;


// ---------------------------------------------------------------------------------------------
// The rhi side.
// ---------------------------------------------------------------------------------------------
// The raw side: its own GL objects in the rhi's context, its own entry-point table.
#define SQ_BENCH_GL(X)                                                                                \
  X(GetError) X(GetIntegerv) X(Enable) X(Disable) X(Disablei) X(Flush) X(ColorMaski) X(Viewport) X(Scissor)     \
  X(GenBuffers) X(DeleteBuffers) X(BindBuffer) X(BufferData) X(BufferSubData) X(BindBufferRange)     \
  X(ClearBufferSubData) X(GetBufferSubData) X(GenTextures) X(DeleteTextures) X(BindTexture)          \
  X(TexStorage2D) X(CreateShader) X(ShaderSource) X(CompileShader) X(GetShaderiv) X(GetShaderInfoLog) \
  X(DeleteShader) X(CreateProgram) X(AttachShader) X(LinkProgram) X(GetProgramiv) X(GetProgramInfoLog) \
  X(DeleteProgram) X(UseProgram) X(GetUniformBlockIndex) X(UniformBlockBinding) X(GetActiveUniformBlockiv) \
  X(GenVertexArrays) X(DeleteVertexArrays) X(BindVertexArray) X(GenFramebuffers) X(DeleteFramebuffers) \
  X(BindFramebuffer) X(FramebufferTexture2D) X(CheckFramebufferStatus) X(DrawBuffers) X(ClearBufferfv) \
  X(DrawArrays) X(DispatchCompute) X(MemoryBarrier) X(FenceSync) X(ClientWaitSync) X(DeleteSync)     \
  X(GenQueries) X(DeleteQueries) X(QueryCounter) X(GetQueryObjectui64v)

struct RawGL {
#define SQ_MEMBER(name) decltype(&::gl##name) name = nullptr;
  SQ_BENCH_GL(SQ_MEMBER)
#undef SQ_MEMBER
};

struct RawSide {
  rhi::Device& device;
  RawGL gl;
  GLuint vao = 0;
  // Graphics.
  GLuint texture = 0, fbo = 0, triangle = 0;
  GLuint queries[2] = {0, 0};
  // Compute.
  GLuint counters = 0, touch = 0;
  GLuint pushRing = 0;
  GLint pushBlockSize = 0;
  GLintptr pushAlign = 16, pushHead = 0;

  GLuint compile(GLenum stage, const char* spirvName) {
    const std::string src = backends::opengl::glsl(device, spirv(spirvName), spirvName);
    const GLuint s = gl.CreateShader(stage);
    const char* text = src.c_str();
    gl.ShaderSource(s, 1, &text, nullptr);
    gl.CompileShader(s);
    GLint ok = GL_FALSE;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetShaderInfoLog(s, sizeof log, nullptr, log);
      throw std::runtime_error(std::string(spirvName) + ": " + log + "\n" + src);
    }
    return s;
  }

  GLuint link(std::initializer_list<GLuint> shaders, const char* name) {
    const GLuint p = gl.CreateProgram();
    for (GLuint s : shaders) gl.AttachShader(p, s);
    gl.LinkProgram(p);
    for (GLuint s : shaders) gl.DeleteShader(s);  // flagged; freed with the program
    GLint ok = GL_FALSE;
    gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {};
      gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
      throw std::runtime_error(std::string(name) + ": " + log);
    }
    return p;
  }

  void check(const char* where) {
    const GLenum e = gl.GetError();
    if (e != GL_NO_ERROR) throw std::runtime_error(std::string("raw GL error ") + std::to_string(e) + " in " + where);
  }

  explicit RawSide(rhi::Device& d) : device(d) {
    backends::opengl::makeCurrent(device);
    auto load = [&](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(backends::opengl::getProcAddress(device, name));
      if (!fn) throw std::runtime_error(std::string("no ") + name);
    };
#define SQ_LOAD(name) load(gl.name, "gl" #name);
    SQ_BENCH_GL(SQ_LOAD)
#undef SQ_LOAD
    gl.GetError();  // whatever the rhi left (nothing: it drains its own errors)

    gl.GenVertexArrays(1, &vao);
    // Target texture and its framebuffer, kept for the benchmark's life.
    gl.GenTextures(1, &texture);
    gl.BindTexture(GL_TEXTURE_2D, texture);
    gl.TexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, kSize, kSize);
    gl.BindTexture(GL_TEXTURE_2D, 0);
    gl.GenFramebuffers(1, &fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture, 0);
    const GLenum drawBuffer = GL_COLOR_ATTACHMENT0;
    gl.DrawBuffers(1, &drawBuffer);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("raw framebuffer incomplete");
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    triangle = link({compile(GL_VERTEX_SHADER, "tri.vert"), compile(GL_FRAGMENT_SHADER, "tri.frag")}, "tri");
    gl.GenQueries(2, queries);

    // Compute: counters zeroed, the push constant block at uniform binding 0 (the GLSL says so
    // too; set by name as the backend does).
    gl.GenBuffers(1, &counters);
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, counters);
    gl.BufferData(GL_SHADER_STORAGE_BUFFER, kCounters * 4, nullptr, GL_DYNAMIC_DRAW);
    const uint32_t zero = 0;
    gl.ClearBufferSubData(GL_SHADER_STORAGE_BUFFER, GL_R32UI, 0, kCounters * 4, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    touch = link({compile(GL_COMPUTE_SHADER, "touch.comp")}, "touch");
    const GLuint block = gl.GetUniformBlockIndex(touch, "sq_push");
    if (block == GL_INVALID_INDEX) throw std::runtime_error("touch.comp: no sq_push block in the backend's GLSL");
    gl.UniformBlockBinding(touch, block, 0);
    gl.GetActiveUniformBlockiv(touch, block, GL_UNIFORM_BLOCK_DATA_SIZE, &pushBlockSize);
    GLint align = 0;
    gl.GetIntegerv(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT, &align);
    pushAlign = std::max<GLintptr>(align, 16);
    gl.GenBuffers(1, &pushRing);
    gl.BindBuffer(GL_COPY_WRITE_BUFFER, pushRing);
    gl.BufferData(GL_COPY_WRITE_BUFFER, kPushRingSize, nullptr, GL_STREAM_DRAW);
    check("setup");
    draws(1, true);
    check("self-check");
  }

  // One dispatch per counter (each adds 1): the counters' growth, for checkSameCounters.
  std::vector<uint32_t> countersAfterOneRound() {
    auto read = [&] {
      std::vector<uint32_t> v(kCounters);
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, counters);
      gl.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, kCounters * 4, v.data());
      gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
      return v;
    };
    backends::opengl::makeCurrent(device);
    const std::vector<uint32_t> before = read();
    dispatches(kCounters);
    gl.MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<uint32_t> after = read();
    check("counters");
    for (uint32_t i = 0; i < kCounters; ++i) after[i] -= before[i];
    return after;
  }

  ~RawSide() {
    backends::opengl::makeCurrent(device);
    gl.DeleteQueries(2, queries);
    gl.DeleteBuffers(1, &pushRing);
    gl.DeleteProgram(touch);
    gl.DeleteBuffers(1, &counters);
    gl.DeleteProgram(triangle);
    gl.DeleteFramebuffers(1, &fbo);
    gl.DeleteTextures(1, &texture);
    gl.DeleteVertexArrays(1, &vao);
  }

  void finish() {  // the backend's submit + wait
    GLsync fence = gl.FenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
    gl.Flush();
    for (;;) {
      const GLenum r = gl.ClientWaitSync(fence, GL_SYNC_FLUSH_COMMANDS_BIT, 1000000000ull);
      if (r == GL_ALREADY_SIGNALED || r == GL_CONDITION_SATISFIED) break;
      if (r == GL_WAIT_FAILED) throw std::runtime_error("glClientWaitSync failed");
    }
    gl.DeleteSync(fence);
  }

  void draws(int64_t n, bool timestamps = false) {
    backends::opengl::makeCurrent(device);
    gl.BindVertexArray(vao);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    if (timestamps) gl.QueryCounter(queries[0], GL_TIMESTAMP);
    // The state of this pipeline (the rhi's other uses of the context change it).
    gl.UseProgram(triangle);
    gl.Disable(GL_CULL_FACE);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disablei(GL_BLEND, 0);
    gl.ColorMaski(0, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.Viewport(0, 0, kSize, kSize);
    gl.Scissor(0, 0, kSize, kSize);  // the scissor test stays on, as the backend keeps it
    const GLfloat clear[4] = {0, 0, 0, 0};
    gl.ClearBufferfv(GL_COLOR, 0, clear);
    for (int64_t i = 0; i < n; ++i) gl.DrawArrays(GL_TRIANGLES, 0, 3);
    if (timestamps) gl.QueryCounter(queries[1], GL_TIMESTAMP);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    finish();
    if (timestamps) {
      GLuint64 t[2] = {0, 0};
      gl.GetQueryObjectui64v(queries[0], GL_QUERY_RESULT, &t[0]);
      gl.GetQueryObjectui64v(queries[1], GL_QUERY_RESULT, &t[1]);
      benchmark::DoNotOptimize(t[1] - t[0]);
    }
  }

  void dispatches(int64_t n) {
    backends::opengl::makeCurrent(device);
    gl.UseProgram(touch);
    gl.BindBufferRange(GL_SHADER_STORAGE_BUFFER, 0, counters, 0, kCounters * 4);
    gl.BindBuffer(GL_COPY_WRITE_BUFFER, pushRing);
    gl.MemoryBarrier(kShaderBarrier);  // the previous iteration's writes -> this one's
    for (int64_t i = 0; i < n; ++i) {
      const uint32_t index = uint32_t(i) % kCounters;
      // Fairness: every dispatch reads and writes the same buffer, so the rhi places a memory
      // barrier between each pair; the raw path places the same one.
      if (i > 0) gl.MemoryBarrier(kShaderBarrier);
      GLintptr off = (pushHead + pushAlign - 1) / pushAlign * pushAlign;
      if (off + pushBlockSize > kPushRingSize) off = 0;  // GL orders the rewrite after the dispatches
      pushHead = off + pushBlockSize;
      gl.BufferSubData(GL_COPY_WRITE_BUFFER, off, sizeof index, &index);
      gl.BindBufferRange(GL_UNIFORM_BUFFER, 0, pushRing, off, pushBlockSize);
      gl.DispatchCompute(1, 1, 1);
    }
    finish();
  }
};

struct Sides {
  RhiSide rhi{"opengl"};
  RawSide raw{*rhi.device};
  Sides() { checkSameCounters(rhi.countersAfterOneRound(), raw.countersAfterOneRound()); }
};
Sides* g = nullptr;

void setItems(benchmark::State& state) { state.SetItemsProcessed(state.iterations() * state.range(0)); }

// (a) draws + fence wait.
void Draws_Rhi(benchmark::State& state) {
  for (auto _ : state) {
    auto& d = *g->rhi.device;
    d.wait(d.submit(g->rhi.recordDraws(state.range(0))));
  }
  setItems(state);
}
void Draws_Raw(benchmark::State& state) {
  for (auto _ : state) g->raw.draws(state.range(0));
  setItems(state);
}

// (b) dependent dispatches + fence wait.
void Dispatches_Rhi(benchmark::State& state) {
  for (auto _ : state) {
    auto& d = *g->rhi.device;
    d.wait(d.submit(g->rhi.recordDispatches(state.range(0))));
  }
  setItems(state);
}
void Dispatches_Raw(benchmark::State& state) {
  for (auto _ : state) g->raw.dispatches(state.range(0));
  setItems(state);
}

// (c) draws with the rhi's per-pass timestamps on (what `squall bench` uses). The backend reads
// the query results when the submission retires (in wait); the raw side reads them after its
// fence wait.
void Draws_RhiTimestamps(benchmark::State& state) {
  for (auto _ : state) {
    auto& d = *g->rhi.device;
    d.wait(d.submit(g->rhi.recordDraws(state.range(0), true)));
  }
  setItems(state);
}
void Draws_RawTimestamps(benchmark::State& state) {
  for (auto _ : state) g->raw.draws(state.range(0), true);
  setItems(state);
}

// Recording only (no GL calls: those happen at submit).
void RecordDraws_Rhi(benchmark::State& state) {
  for (auto _ : state) {
    rhi::CommandList cmd = g->rhi.recordDraws(state.range(0));
    benchmark::DoNotOptimize(cmd.commandCount());
  }
  setItems(state);
}

#define SQUALL_BENCH(fn) \
  BENCHMARK(fn)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond)->UseRealTime()
SQUALL_BENCH(Draws_Rhi);
SQUALL_BENCH(Draws_Raw);
SQUALL_BENCH(Dispatches_Rhi);
SQUALL_BENCH(Dispatches_Raw);
SQUALL_BENCH(Draws_RhiTimestamps);
SQUALL_BENCH(Draws_RawTimestamps);
SQUALL_BENCH(RecordDraws_Rhi);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    Sides sides;
    g = &sides;
    benchmark::AddCustomContext("device", sides.rhi.device->info().deviceName);
    benchmark::AddCustomContext("api", sides.rhi.device->info().api);
    benchmark::AddCustomContext("validation", sides.rhi.device->info().validation ? "on" : "off");
    benchmark::RunSpecifiedBenchmarks();
    sides.rhi.device->waitIdle();
    g = nullptr;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "squall_bench_rhi_overhead_gl: %s\n", e.what());
    return 1;
  }
  benchmark::Shutdown();
  return 0;
}
