// Buffer layouts: std140 uniform blocks, std430 storage blocks and push constants with vec3,
// arrays and structs. A compute shader copies every member, in declaration order, to a buffer of
// words; the host wrote each member at the offset the layout rules give (listed below, worked out
// by hand from the GLSL spec's rules) and garbage in the padding. Exact: bits are copied.
#include <algorithm>
#include <bit>
#include <cstring>

#include "helpers.h"

namespace squall::conformance {

namespace {

enum class Kind { F, U, I };  // float, uint, int member

struct Field {
  uint32_t offset;
  Kind kind;
};

// The value the host writes for output word k (distinct for every word, exact in float).
uint32_t fieldBits(size_t k, Kind kind) {
  switch (kind) {
    case Kind::F: return std::bit_cast<uint32_t>(float((k % 2 ? -1.0 : 1.0) * (1.5 + 0.75 * double(k))));
    case Kind::U: return 0xC0DE0000u + uint32_t(k);
    case Kind::I: return std::bit_cast<uint32_t>(-3 - int32_t(k));
  }
  return 0;
}

// Fills size bytes with 0xCD padding and each field's value at its offset. first: the index of
// the first field's output word.
std::vector<std::byte> layoutBytes(size_t size, const std::vector<Field>& fields, size_t first) {
  std::vector<std::byte> bytes(size, std::byte{0xCD});
  for (size_t i = 0; i < fields.size(); ++i) {
    const uint32_t bits = fieldBits(first + i, fields[i].kind);
    std::memcpy(bytes.data() + fields[i].offset, &bits, 4);
  }
  return bytes;
}

std::vector<uint32_t> expectedWords(const std::vector<Field>& fields, size_t first) {
  std::vector<uint32_t> w;
  for (size_t i = 0; i < fields.size(); ++i) w.push_back(fieldBits(first + i, fields[i].kind));
  return w;
}

// Scalars of a vector or array member at offset, stride apart.
void add(std::vector<Field>& f, uint32_t offset, uint32_t count, Kind kind, uint32_t stride = 4) {
  for (uint32_t i = 0; i < count; ++i) f.push_back({offset + i * stride, kind});
}

rhi::Buffer outputBuffer(Context& ctx, size_t words) {
  const std::vector<uint32_t> zeros(words, 0);
  return ctx.buffer({.size = words * 4, .usage = rhi::kBufferStorage, .name = "layout-out"}, rhi::bytesOf(zeros));
}

// ubo_layout.comp's blocks. Params (std140, 192 bytes):
//   float a @0; vec3 b @16 (vec3 aligns to 16); float c @28 (in the vec3's last 4 bytes);
//   vec2 d @32; float arr[3] @48, stride 16 (std140 rounds array strides up to vec4);
//   Pair {vec3 p; uint q;} s[2] @96, stride 16 (p @+0, q @+12); mat3 m @128, columns
//   vec3 at stride 16; vec4 e @176.
// Persistent (std140): uvec4 u @0; ivec2 iv @16; float f @24.
// Params comes through setUniforms (transient data), Persistent through bindBuffer of a uniform
// buffer at an offset of the device's uniform alignment.
Result uniformBufferStd140(Context& ctx) {
  ctx.require(ctx.caps().compute && ctx.caps().storageBuffers, "compute with storage buffers");
  std::vector<Field> params;
  add(params, 0, 1, Kind::F);
  add(params, 16, 3, Kind::F);
  add(params, 28, 1, Kind::F);
  add(params, 32, 2, Kind::F);
  add(params, 48, 3, Kind::F, 16);
  for (uint32_t k = 0; k < 2; ++k) {
    add(params, 96 + 16 * k, 3, Kind::F);
    add(params, 96 + 16 * k + 12, 1, Kind::U);
  }
  for (uint32_t col = 0; col < 3; ++col) add(params, 128 + 16 * col, 3, Kind::F);
  add(params, 176, 4, Kind::F);
  std::vector<Field> persistent;
  add(persistent, 0, 4, Kind::U);
  add(persistent, 16, 2, Kind::I);
  add(persistent, 24, 1, Kind::F);

  const auto paramBytes = layoutBytes(192, params, 0);
  const uint32_t align = std::max(ctx.caps().limits.uniformBufferAlignment, 4u);
  std::vector<std::byte> persistentBytes(align, std::byte{0xEE});
  const auto block = layoutBytes(32, persistent, params.size());
  persistentBytes.insert(persistentBytes.end(), block.begin(), block.end());
  rhi::Buffer ubo = ctx.buffer(
      {.size = persistentBytes.size(), .usage = rhi::kBufferUniform, .name = "persistent-ubo"}, persistentBytes);
  const size_t words = params.size() + persistent.size();
  rhi::Buffer out = outputBuffer(ctx, words);
  rhi::Pipeline p = ctx.pipeline(rhi::ComputePipelineDesc{.compute = ctx.shader("ubo_layout.comp"), .name = "ubo"});
  rhi::CommandList cmd = ctx.device().commands("uniform_buffer_std140");
  cmd.beginPass("std140");
  cmd.setPipeline(p);
  // By (set, binding): reflection_bindings checks the names.
  cmd.setUniforms(0, 0, paramBytes);
  cmd.bindBuffer(0, 1, ubo, align, 32);
  cmd.bindBuffer(0, 2, out);
  cmd.dispatch(1);
  cmd.endPass();
  ctx.submitAndWait(std::move(cmd));
  std::vector<uint32_t> expected = expectedWords(params, 0);
  const auto rest = expectedWords(persistent, params.size());
  expected.insert(expected.end(), rest.begin(), rest.end());
  ctx.expectBytes(ctx.device().readBuffer(out), rhi::bytesOf(expected), "members (std140)");
  return ctx.result();
}

// ssbo_layout.comp's Input (std430):
//   float a @0; vec3 b @16; float c @28; vec2 d @32; float arr[3] @40, stride 4 (std430 keeps
//   scalar strides); Pair s[2] @64 (struct aligned to its vec3's 16), stride 16; vec4 e @96;
//   vec3 v3[2] @112, stride 16 (a vec3's alignment); uint tail[] @144 (5 elements here).
Result storageBufferStd430(Context& ctx) {
  ctx.require(ctx.caps().compute && ctx.caps().storageBuffers, "compute with storage buffers");
  std::vector<Field> f;
  add(f, 0, 1, Kind::F);
  add(f, 16, 3, Kind::F);
  add(f, 28, 1, Kind::F);
  add(f, 32, 2, Kind::F);
  add(f, 40, 3, Kind::F);
  for (uint32_t k = 0; k < 2; ++k) {
    add(f, 64 + 16 * k, 3, Kind::F);
    add(f, 64 + 16 * k + 12, 1, Kind::U);
  }
  add(f, 96, 4, Kind::F);
  for (uint32_t k = 0; k < 2; ++k) add(f, 112 + 16 * k, 3, Kind::F);
  add(f, 144, 5, Kind::U);
  const auto bytes = layoutBytes(164, f, 0);
  rhi::Buffer in = ctx.buffer({.size = bytes.size(), .usage = rhi::kBufferStorage, .name = "std430-in"}, bytes);
  rhi::Buffer out = outputBuffer(ctx, f.size());
  rhi::Pipeline p = ctx.pipeline(rhi::ComputePipelineDesc{.compute = ctx.shader("ssbo_layout.comp"), .name = "ssbo"});
  rhi::CommandList cmd = ctx.device().commands("storage_buffer_std430");
  cmd.beginPass("std430");
  cmd.setPipeline(p);
  cmd.bindBuffer(0, 0, in);
  cmd.bindBuffer(0, 1, out);
  cmd.dispatch(1);
  cmd.endPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.expectBytes(ctx.device().readBuffer(out), rhi::bytesOf(expectedWords(f, 0)), "members (std430)");
  return ctx.result();
}

// push_constants.comp's block (std430, 48 bytes): vec4 color @0; uint a @16; float b @20;
// uvec2 c @24; vec3 d @32; float e @44 — every word in use, so output word k is input word k.
// Pushed in two calls (bytes [0, 24) and [24, 48) at offset 24).
Result pushConstants(Context& ctx) {
  ctx.require(ctx.caps().compute && ctx.caps().storageBuffers, "compute with storage buffers");
  ctx.require(ctx.caps().limits.maxPushConstantSize >= 48, "48 bytes of push constants");
  std::vector<Field> f;
  add(f, 0, 4, Kind::F);
  add(f, 16, 1, Kind::U);
  add(f, 20, 1, Kind::F);
  add(f, 24, 2, Kind::U);
  add(f, 32, 3, Kind::F);
  add(f, 44, 1, Kind::F);
  const auto bytes = layoutBytes(48, f, 0);
  rhi::Buffer out = outputBuffer(ctx, f.size());
  rhi::Pipeline p = ctx.pipeline(rhi::ComputePipelineDesc{.compute = ctx.shader("push_constants.comp"), .name = "push"});
  rhi::CommandList cmd = ctx.device().commands("push_constants");
  cmd.beginPass("push constants");
  cmd.setPipeline(p);
  cmd.bindBuffer("Output", out);
  cmd.pushConstants(std::span(bytes).first(24), 0);
  cmd.pushConstants(std::span(bytes).subspan(24), 24);
  cmd.dispatch(1);
  cmd.endPass();
  ctx.submitAndWait(std::move(cmd));
  ctx.expectBytes(ctx.device().readBuffer(out), rhi::bytesOf(expectedWords(f, 0)), "members (push constants)");
  return ctx.result();
}

// What reflection reports for these shaders, against reflection.h's contract: a block's binding
// is named by its block (type) name, a texture by its variable name; minSize is the
// declared size (std140 Params: 192 bytes; std430 Input without its runtime array: 144); the
// push constant block of push_constants.comp is 48 bytes. Bind-by-name depends on these names.
Result reflectionBindings(Context& ctx) {
  struct Expected {
    const char* shader;
    uint32_t binding;
    const char* name;
    rhi::BindingType type;
    uint64_t minSize;
  };
  const Expected expected[] = {
      {"ubo_layout.comp", 0, "Params", rhi::BindingType::UniformBuffer, 192},
      {"ubo_layout.comp", 1, "Persistent", rhi::BindingType::UniformBuffer, 0},
      {"ubo_layout.comp", 2, "Output", rhi::BindingType::StorageBuffer, 0},
      {"ssbo_layout.comp", 0, "Input", rhi::BindingType::StorageBuffer, 144},
      {"pulled_quads.vert", 0, "Quads", rhi::BindingType::StorageBuffer, 0},
      {"sample_fullscreen.frag", 0, "tex", rhi::BindingType::SampledTexture, 0},
  };
  // Most of these shaders are compute shaders over storage buffers: the device must accept them.
  ctx.require(ctx.caps().compute && ctx.caps().storageBuffers, "compute shaders with storage buffers");
  for (const Expected& e : expected) {
    const rhi::ShaderReflection& r = ctx.device().reflection(ctx.shader(e.shader));
    const std::string where = std::string(e.shader) + " set 0 binding " + std::to_string(e.binding);
    const auto it = std::find_if(r.bindings.begin(), r.bindings.end(),
                                 [&](const rhi::BindingInfo& b) { return b.set == 0 && b.binding == e.binding; });
    if (!ctx.check(it != r.bindings.end(), where + ": not reflected")) continue;
    ctx.check(it->name == e.name, where + ": named '" + it->name + "', expected '" + e.name + "'");
    ctx.check(it->type == e.type, where + ": reflected as " + rhi::toString(it->type) + ", expected " +
                                      rhi::toString(e.type));
    if (e.minSize) ctx.expectEqual(it->minSize, e.minSize, where + ": minSize");
    ctx.check(r.findBinding(e.name) == &*it, where + ": findBinding(\"" + std::string(e.name) + "\") does not find it");
  }
  ctx.expectEqual(ctx.device().reflection(ctx.shader("push_constants.comp")).pushConstantSize, 48,
                  "push_constants.comp: pushConstantSize");
  return ctx.result();
}

}  // namespace

void registerLayoutCases(std::vector<Case>& out) {
  out.push_back({"uniform_buffer_std140", "std140 uniform blocks: vec3, arrays, structs, mat3", uniformBufferStd140});
  out.push_back({"storage_buffer_std430", "std430 storage blocks: vec3, arrays, structs, runtime array",
                 storageBufferStd430});
  out.push_back({"push_constants", "a push constant block written in two ranges", pushConstants});
  out.push_back({"reflection_bindings", "binding names, types and sizes from reflection", reflectionBindings});
}

}  // namespace squall::conformance
