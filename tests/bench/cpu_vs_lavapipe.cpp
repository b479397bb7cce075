// The CPU backend against lavapipe (Mesa's Vulkan on llvmpipe): six workloads, the same rhi
// calls and SPIR-V on both devices, in one run, with the same number of threads.
//
//   fullscreen  1280x720 full-screen fragment pass: an SAO-like shader, 8 depth taps on a
//               spiral (sin/cos per tap), textureLod + texelFetch
//   compute     the same shader as a 1280x720 compute pass (8x8 workgroups, imageStore)
//   small_tris  200,000 triangles of a few pixels each (100,000 indexed quads), depth tested,
//               colour interpolated
//   gs_sprites  100,000 points expanded to quads by a geometry shader, alpha blended
//   branchy     1280x720 full-screen fragment pass with divergent control flow: a loop whose
//               trip count differs per pixel (0-47), break, continue, and a discard of a quarter
//               of the pixels (branchy.frag)
//   taps16      1280x720 full-screen fragment pass of 16 bilinear textureLod lookups per pixel
//               on an RGBA8 texture (taps16.frag)
//
// Each iteration records, submits and waits for one command list. The thread count is
// SQUALL_BENCH_THREADS (default: the machine's cores), given to the CPU backend as
// SQUALL_CPU_THREADS and to llvmpipe as LP_NUM_THREADS before either device exists. After the
// runs, a table gives cpu time / lavapipe time per workload from the medians (or means when
// not repeated).
#include <benchmark/benchmark.h>

#include <squall/backends.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

SQUALL_DECLARE_SHADER_LIBRARY(squall_bench_shaders)

namespace {

using namespace squall;

constexpr uint32_t kWidth = 1280, kHeight = 720;
constexpr uint32_t kQuads = 100000;
constexpr uint32_t kSprites = 100000;

std::span<const uint32_t> spirv(const char* name) { return shaders::find(shaders::squall_bench_shaders(), name).spirv(); }

// A small deterministic generator (the same data on both devices).
struct Random {
  uint32_t state;
  float next() {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 24);
  }
};

struct Workloads {
  std::unique_ptr<rhi::Device> device;
  rhi::Texture depth, color, storage, depthTarget, pattern;
  rhi::Sampler clampLinear;
  rhi::Pipeline sao, saoCompute, smallTris, sprites, branchy, taps16;
  rhi::Buffer quadVertices, quadIndices, spritePoints;

  explicit Workloads(const char* backend) {
    device = createDevice({.backend = backend, .validation = false});
    auto& d = *device;
    depth = d.createTexture({.format = rhi::Format::R32F, .width = kWidth, .height = kHeight, .name = "bench.depth"});
    std::vector<float> z(size_t(kWidth) * kHeight);
    for (uint32_t y = 0; y < kHeight; ++y)
      for (uint32_t x = 0; x < kWidth; ++x)  // rolling ground with boxes standing on it
        z[size_t(y) * kWidth + x] = 0.5f + 0.1f * std::sin(float(x) * 0.02f) * std::cos(float(y) * 0.03f) -
                                    (((x / 64) + (y / 48)) % 3 == 0 ? 0.2f : 0.0f);
    d.writeTexture(depth, rhi::bytesOf(z));
    color = d.createTexture({.format = rhi::Format::RGBA8Unorm, .width = kWidth, .height = kHeight,
                             .usage = rhi::kTextureRenderTarget, .name = "bench.color"});
    storage = d.createTexture({.format = rhi::Format::RGBA8Unorm, .width = kWidth, .height = kHeight,
                               .usage = rhi::kTextureStorage, .name = "bench.storage"});
    depthTarget = d.createTexture({.format = rhi::Format::D32F, .width = kWidth, .height = kHeight,
                                   .usage = rhi::kTextureRenderTarget, .name = "bench.depthTarget"});
    clampLinear = d.createSampler({.minFilter = rhi::Filter::Linear, .magFilter = rhi::Filter::Linear,
                                   .addressU = rhi::AddressMode::ClampToEdge,
                                   .addressV = rhi::AddressMode::ClampToEdge});

    const rhi::Shader fullscreen = d.createShader(spirv("fullscreen.vert"), "fullscreen.vert");
    sao = d.createPipeline(rhi::GraphicsPipelineDesc{.vertex = fullscreen,
                                                     .fragment = d.createShader(spirv("sao.frag"), "sao.frag"),
                                                     .colorTargets = {{.format = rhi::Format::RGBA8Unorm}},
                                                     .name = "bench.sao"});
    branchy = d.createPipeline(rhi::GraphicsPipelineDesc{
        .vertex = fullscreen,
        .fragment = d.createShader(spirv("branchy.frag"), "branchy.frag"),
        .colorTargets = {{.format = rhi::Format::RGBA8Unorm}},
        .name = "bench.branchy"});
    taps16 = d.createPipeline(rhi::GraphicsPipelineDesc{
        .vertex = fullscreen,
        .fragment = d.createShader(spirv("taps16.frag"), "taps16.frag"),
        .colorTargets = {{.format = rhi::Format::RGBA8Unorm}},
        .name = "bench.taps16"});
    // The texture taps16 filters: smooth gradients with noise on top (every bilinear blend
    // of four texels differs from its neighbours').
    {
      std::vector<uint8_t> texels(size_t(kWidth) * kHeight * 4);
      Random noise{7};
      for (uint32_t y = 0; y < kHeight; ++y)
        for (uint32_t x = 0; x < kWidth; ++x) {
          uint8_t* t = &texels[(size_t(y) * kWidth + x) * 4];
          t[0] = uint8_t((x * 255) / kWidth);
          t[1] = uint8_t((y * 255) / kHeight);
          t[2] = uint8_t(noise.next() * 255.0f);
          t[3] = 255;
        }
      pattern = d.createTexture(
          {.format = rhi::Format::RGBA8Unorm, .width = kWidth, .height = kHeight, .name = "bench.pattern"});
      d.writeTexture(pattern, rhi::bytesOf(texels));
    }
    saoCompute = d.createPipeline(
        rhi::ComputePipelineDesc{.compute = d.createShader(spirv("sao.comp"), "sao.comp"), .name = "bench.sao.comp"});

    // Quads of 2-4 pixels a side at random places and depths.
    struct QuadVertex {
      float position[4];
      float color[4];
    };
    std::vector<QuadVertex> verts;
    std::vector<uint32_t> indices;
    Random r{1};
    for (uint32_t q = 0; q < kQuads; ++q) {
      const float cx = r.next() * 2 - 1, cy = r.next() * 2 - 1, z = r.next();
      const float sx = (2 + 2 * r.next()) / float(kWidth), sy = (2 + 2 * r.next()) / float(kHeight);
      const float c[4] = {r.next(), r.next(), r.next(), 1};
      const uint32_t base = uint32_t(verts.size());
      for (int k = 0; k < 4; ++k)
        verts.push_back({{cx + ((k & 1) ? sx : -sx), cy + ((k & 2) ? sy : -sy), z, 1}, {c[0], c[1], c[2], c[3]}});
      for (uint32_t i : {0u, 1u, 2u, 2u, 1u, 3u}) indices.push_back(base + i);
    }
    quadVertices = d.createBuffer({.size = verts.size() * sizeof(QuadVertex), .usage = rhi::kBufferVertex,
                                   .name = "bench.quadVertices"},
                                  rhi::bytesOf(verts));
    quadIndices = d.createBuffer(
        {.size = indices.size() * 4, .usage = rhi::kBufferIndex, .name = "bench.quadIndices"}, rhi::bytesOf(indices));
    smallTris = d.createPipeline(rhi::GraphicsPipelineDesc{
        .vertex = d.createShader(spirv("small_tri.vert"), "small_tri.vert"),
        .fragment = d.createShader(spirv("color.frag"), "color.frag"),
        .vertexLayout = {.buffers = {{.stride = sizeof(QuadVertex)}},
                         .attributes = {{.location = 0, .format = rhi::VertexFormat::Float4, .offset = 0},
                                        {.location = 1, .format = rhi::VertexFormat::Float4, .offset = 16}}},
        .colorTargets = {{.format = rhi::Format::RGBA8Unorm}},
        .depth = {.format = rhi::Format::D32F, .test = true, .write = true, .compare = rhi::CompareOp::Less},
        .name = "bench.smallTris"});

    // Points with a size of 3-9 pixels high (a third as wide).
    std::vector<float> points;
    for (uint32_t i = 0; i < kSprites; ++i)
      for (float v : {r.next() * 2 - 1, r.next() * 2 - 1, r.next(), (3 + 6 * r.next()) * 2 / float(kHeight)})
        points.push_back(v);
    spritePoints = d.createBuffer(
        {.size = points.size() * 4, .usage = rhi::kBufferVertex, .name = "bench.spritePoints"}, rhi::bytesOf(points));
    rhi::BlendState alpha{.enabled = true,
                          .srcColor = rhi::BlendFactor::SrcAlpha,
                          .dstColor = rhi::BlendFactor::OneMinusSrcAlpha,
                          .srcAlpha = rhi::BlendFactor::One,
                          .dstAlpha = rhi::BlendFactor::OneMinusSrcAlpha};
    sprites = d.createPipeline(rhi::GraphicsPipelineDesc{
        .vertex = d.createShader(spirv("sprite.vert"), "sprite.vert"),
        .geometry = d.createShader(spirv("sprite.geom"), "sprite.geom"),
        .fragment = d.createShader(spirv("color.frag"), "color.frag"),
        .vertexLayout = {.buffers = {{.stride = 16}},
                         .attributes = {{.location = 0, .format = rhi::VertexFormat::Float4, .offset = 0}}},
        .topology = rhi::Topology::Points,
        .colorTargets = {{.format = rhi::Format::RGBA8Unorm, .blend = alpha}},
        .name = "bench.sprites"});
  }

  void run(const std::string& workload) {
    rhi::CommandList cmd = device->commands(workload);
    if (workload == "fullscreen") {
      cmd.beginRenderPass({.name = "sao", .colors = {{.texture = color}}});
      cmd.setPipeline(sao);
      cmd.bindTexture("depthTexture", depth, clampLinear);
      cmd.draw(3);
      cmd.endRenderPass();
    } else if (workload == "branchy" || workload == "taps16") {
      cmd.beginRenderPass({.name = workload, .colors = {{.texture = color}}});
      cmd.setPipeline(workload == "branchy" ? branchy : taps16);
      if (workload == "taps16") cmd.bindTexture("colorTexture", pattern, clampLinear);
      cmd.draw(3);
      cmd.endRenderPass();
    } else if (workload == "compute") {
      cmd.setPipeline(saoCompute);
      cmd.bindTexture("depthTexture", depth, clampLinear);
      cmd.bindStorageTexture("outImage", storage);
      cmd.dispatch(kWidth / 8, kHeight / 8);
    } else if (workload == "small_tris") {
      cmd.beginRenderPass({.name = "tris", .colors = {{.texture = color}}, .depth = {.texture = depthTarget}});
      cmd.setPipeline(smallTris);
      cmd.setVertexBuffer(0, quadVertices);
      cmd.setIndexBuffer(quadIndices, rhi::IndexType::Uint32);
      cmd.drawIndexed(kQuads * 6);
      cmd.endRenderPass();
    } else {
      cmd.beginRenderPass({.name = "sprites", .colors = {{.texture = color}}});
      cmd.setPipeline(sprites);
      cmd.setVertexBuffer(0, spritePoints);
      cmd.draw(kSprites);
      cmd.endRenderPass();
    }
    device->wait(device->submit(std::move(cmd)));
  }

  // What the workload wrote: its colour target, or the compute pass's image.
  rhi::ImageData output(const std::string& workload) { return device->readTexture(workload == "compute" ? storage : color); }
};

// Before anything is timed, both devices must have drawn the same picture: the channels (RGBA8)
// that differ by more than 2 levels, and the largest difference. The budget, 0.1% of the
// channels, is above what the two rasterizers differ by on triangle edges and in the shaders'
// rounding (printed at every run; measured here: none for fullscreen and compute, largest
// difference 1; 157 and 397 of 3.7 million channels for small_tris and gs_sprites, edge pixels
// of the quads and sprites), and far below what a missing pass or a wrong shader changes (most
// of the image).
struct Agreement {
  size_t beyond = 0, channels = 0;
  int largest = 0;
  bool ok() const { return beyond * 1000 <= channels; }
};
Agreement compare(const rhi::ImageData& a, const rhi::ImageData& b) {
  Agreement r;
  r.channels = a.bytes.size();
  if (a.bytes.size() != b.bytes.size()) return {.beyond = r.channels, .channels = r.channels, .largest = 255};
  for (size_t i = 0; i < a.bytes.size(); ++i) {
    const int d = std::abs(int(uint8_t(a.bytes[i])) - int(uint8_t(b.bytes[i])));
    r.largest = std::max(r.largest, d);
    r.beyond += d > 2;
  }
  return r;
}

Workloads& workloads(const std::string& backend);

// Runs each workload once on both devices and compares what they wrote; false (and a line
// naming the workload) when they disagree, so a broken side is never timed.
bool outputsAgree(const std::vector<const char*>& names) {
  bool all = true;
  for (const char* w : names) {
    Workloads &cpu = workloads("cpu"), &lavapipe = workloads("vulkan");
    cpu.run(w);
    lavapipe.run(w);
    const Agreement a = compare(cpu.output(w), lavapipe.output(w));
    std::printf("%-13s cpu and lavapipe outputs: %zu of %zu channels differ by more than 2 levels, largest %d: %s\n", w,
                a.beyond, a.channels, a.largest, a.ok() ? "agree" : "DISAGREE");
    all = all && a.ok();
  }
  // The check's own negative control: an image against its inversion must disagree.
  rhi::ImageData inverted = workloads("cpu").output("fullscreen");
  for (auto& byte : inverted.bytes) byte = std::byte(255 - uint8_t(byte));
  if (compare(workloads("cpu").output("fullscreen"), inverted).ok()) {
    std::printf("the agreement check accepts an inverted image: it checks nothing\n");
    return false;
  }
  return all;
}

Workloads& workloads(const std::string& backend) {
  static std::map<std::string, std::unique_ptr<Workloads>> all;
  auto& w = all[backend];
  if (!w) w = std::make_unique<Workloads>(backend.c_str());
  return *w;
}

void runWorkload(benchmark::State& state, const std::string& backend, const std::string& workload) {
  try {
    Workloads& w = workloads(backend);
    w.run(workload);  // warm: pipelines compiled, memory touched
    for (auto _ : state) w.run(workload);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
  }
}

// Prints the usual table, then cpu/lavapipe per workload from the aggregate rows.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      // workload/backend, without the suffixes (min_time, real_time) the library appends
      const std::string full = run.run_name.function_name;
      const std::string name = full.substr(0, full.find('/', full.find('/') + 1));
      const bool aggregate = run.run_type == Run::RT_Aggregate;
      if (aggregate && run.aggregate_name != "median") continue;
      if (!aggregate && run.repetitions > 1) continue;
      times_[name] = run.GetAdjustedRealTime();
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nworkload      cpu / lavapipe (real time, %s)\n", "median of repetitions where repeated");
    for (const char* w : {"fullscreen", "compute", "small_tris", "gs_sprites", "branchy", "taps16"}) {
      const auto cpu = times_.find(std::string(w) + "/cpu"), lvp = times_.find(std::string(w) + "/vulkan");
      if (cpu == times_.end() || lvp == times_.end()) continue;
      std::printf("%-13s %.2f  (%.2f ms / %.2f ms)\n", w, cpu->second / lvp->second, cpu->second, lvp->second);
    }
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("SQUALL_BENCH_THREADS");
  const std::string threads = env && *env ? env : std::to_string(std::max(1u, std::thread::hardware_concurrency()));
  setenv("SQUALL_CPU_THREADS", threads.c_str(), 1);
  setenv("LP_NUM_THREADS", threads.c_str(), 1);
  benchmark::AddCustomContext("threads (cpu backend and llvmpipe)", threads);
  const std::vector<const char*> names = {"fullscreen", "compute", "small_tris", "gs_sprites", "branchy", "taps16"};
  if (!outputsAgree(names)) return 1;
  for (const char* w : names)
    for (const char* b : {"cpu", "vulkan"})
      benchmark::RegisterBenchmark((std::string(w) + "/" + b).c_str(), runWorkload, std::string(b), std::string(w))
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->MinTime(0.5);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
