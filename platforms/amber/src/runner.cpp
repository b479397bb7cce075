// Runs a parsed AmberScript through the rhi (and nothing below it): the commands in order, each
// its own submission, and the EXPECTs on what the device read back. The comparison rules are
// amber's (src/verifier.cc of google/amber), written out at each check below.
#include "script.h"

#include <squall/amber.h>
#include <squall/conformance.h>
#include <squall/rhi/reflection.h>

#include <algorithm>
#include <charconv>
#include <optional>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <tuple>

namespace squall::amber {
namespace {

// Thrown when the device lacks what a command needs (Result::Skipped, the message says what).
struct SkipRun {
  std::string why;
};

rhi::Format rhiFormat(ImageFormat f) {
  switch (f) {
    // squall has no BGRA format: B8G8R8A8_UNORM is stored as RGBA8; every probe reads channels
    // by name (R, G, B, A), so the byte order in memory is never observed by a script here.
    case ImageFormat::B8G8R8A8Unorm: return rhi::Format::RGBA8Unorm;
    case ImageFormat::R8G8B8A8Unorm: return rhi::Format::RGBA8Unorm;
    case ImageFormat::R32G32B32A32Sfloat: return rhi::Format::RGBA32F;
    case ImageFormat::D32Sfloat: return rhi::Format::D32F;
    case ImageFormat::None: break;
  }
  return rhi::Format::Undefined;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// A value of a buffer component, read as the scalar type (amber compares in the buffer's type).
struct Value {
  bool isFloat = false;
  double d = 0;
  int64_t i = 0;
  uint64_t u = 0;
  bool isSigned = false;
  double asDouble() const { return isFloat ? d : isSigned ? double(i) : double(u); }
};

Value readValue(const std::byte* p, Scalar s) {
  Value v;
  v.isFloat = isFloat(s);
  v.isSigned = isSigned(s);
  switch (s) {
    case Scalar::Int8: { int8_t x; std::memcpy(&x, p, 1); v.i = x; break; }
    case Scalar::Int16: { int16_t x; std::memcpy(&x, p, 2); v.i = x; break; }
    case Scalar::Int32: { int32_t x; std::memcpy(&x, p, 4); v.i = x; break; }
    case Scalar::Int64: { int64_t x; std::memcpy(&x, p, 8); v.i = x; break; }
    case Scalar::Uint8: { uint8_t x; std::memcpy(&x, p, 1); v.u = x; break; }
    case Scalar::Uint16: { uint16_t x; std::memcpy(&x, p, 2); v.u = x; break; }
    case Scalar::Uint32: { uint32_t x; std::memcpy(&x, p, 4); v.u = x; break; }
    case Scalar::Uint64: { uint64_t x; std::memcpy(&x, p, 8); v.u = x; break; }
    case Scalar::Float: { float x; std::memcpy(&x, p, 4); v.d = x; break; }
    case Scalar::Double: { double x; std::memcpy(&x, p, 8); v.d = x; break; }
  }
  return v;
}

// The expected value as written, converted to the component's type (as amber's CheckValue does:
// static_cast<T> of the script's value). The parser checked that it parses.
Value expectedValue(const std::string& text, Scalar s) {
  std::vector<std::byte> b(8);
  Value v;
  v.isFloat = isFloat(s);
  v.isSigned = isSigned(s);
  if (v.isFloat) {
    double d = 0;
    std::from_chars(text.data(), text.data() + text.size(), d);
    if (text.starts_with("0x")) {
      uint64_t bits = 0;
      std::from_chars(text.data() + 2, text.data() + text.size(), bits, 16);
      if (s == Scalar::Float) {
        const uint32_t w = uint32_t(bits);
        float f;
        std::memcpy(&f, &w, 4);
        d = f;
      } else {
        std::memcpy(&d, &bits, 8);
      }
    }
    v.d = s == Scalar::Float ? double(float(d)) : d;
    return v;
  }
  const bool hex = text.starts_with("0x");
  const char* b0 = text.data() + (hex ? 2 : 0);
  if (v.isSigned && !hex) std::from_chars(b0, text.data() + text.size(), v.i);
  else {
    std::from_chars(b0, text.data() + text.size(), v.u, hex ? 16 : 10);
    v.i = int64_t(v.u);
  }
  return v;
}

// amber's IsEqualWithTolerance (verifier.cc): |actual - expected| within the tolerance, absolute
// or a percentage of |expected|.
bool withinTolerance(double actual, double expected, double tolerance, bool percent) {
  const double diff = std::fabs(actual - expected);
  return percent ? diff <= tolerance / 100.0 * std::fabs(expected) : diff <= tolerance;
}

// amber's ProbeSSBO comparison of one value (verifier.cc, CheckValue): integers exactly; floats
// for EQ/NE within kEpsilon = 0.000001 *percent* of the expected value (in effect exact in float),
// or within the script's TOLERANCE (its first value) for EQ with a TOLERANCE.
bool compareValue(const Value& a, const Value& e, Compare cmp, const std::vector<Tolerance>& tol) {
  constexpr double kEpsilon = 0.000001;
  const bool fuzzy = !tol.empty();
  auto eq = [&] {
    if (fuzzy) return withinTolerance(a.asDouble(), e.asDouble(), tol[0].value, tol[0].percent);
    if (!a.isFloat) return a.isSigned ? a.i == e.i : a.u == e.u;
    return withinTolerance(a.d, e.d, kEpsilon, true);
  };
  auto less = [&] {
    if (a.isFloat) return a.d < e.d;
    return a.isSigned ? a.i < e.i : a.u < e.u;
  };
  auto equalExact = [&] {
    if (a.isFloat) return a.d == e.d;
    return a.isSigned ? a.i == e.i : a.u == e.u;
  };
  switch (cmp) {
    case Compare::Eq: return eq();
    case Compare::Ne: return !eq();
    case Compare::Lt: return less();
    case Compare::Le: return less() || equalExact();
    case Compare::Gt: return !less() && !equalExact();
    case Compare::Ge: return !less();
  }
  return false;
}

const char* compareName(Compare c) {
  switch (c) {
    case Compare::Eq: return "==";
    case Compare::Ne: return "!=";
    case Compare::Lt: return "<";
    case Compare::Le: return "<=";
    case Compare::Gt: return ">";
    case Compare::Ge: return ">=";
  }
  return "?";
}

std::string valueText(const Value& v) {
  if (v.isFloat) return fmt(v.d);
  return v.isSigned ? std::to_string(v.i) : std::to_string(v.u);
}

class Runner {
 public:
  Runner(const Script& s, rhi::Device& d) : s_(s), dev_(d) {}
  ~Runner() {
    try {
      dev_.waitIdle();
    } catch (...) {
    }
    for (auto& [k, p] : pipelines_) dev_.destroy(p);
    for (auto& sh : shaders_)
      if (sh) dev_.destroy(sh);
    for (auto& b : buffers_)
      if (b) dev_.destroy(b);
    for (auto& t : textures_)
      if (t) dev_.destroy(t);
    for (auto& sm : samplers_)
      if (sm) dev_.destroy(sm);
    for (auto& t : hiddenTextures_) dev_.destroy(t);
  }

  Result run() {
    try {
      checkFeatures();
      checkCapabilities();
      createResources();
      for (const Command& c : s_.commands) {
        try {
          if (auto failure = execute(c)) return {Status::Failed, *failure};
        } catch (const SkipRun&) {
          throw;
        } catch (const Error& e) {
          throw Error(located(c.line, e.what()));
        }
      }
      dev_.waitIdle();
      std::string messages;
      for (const auto& m : dev_.takeMessages())
        if (!conformance::isAllowed(m, conformance::validationAllowList())) messages += "\n  " + m;
      if (!messages.empty()) return {Status::Failed, s_.file + ": validation messages:" + messages};
      return {Status::Passed, ""};
    } catch (const SkipRun& e) {
      return {Status::Skipped, e.why};
    }
  }

 private:
  std::string located(int line, const std::string& msg) const {
    if (msg.starts_with(s_.file + ":")) return msg;
    return s_.file + ":" + std::to_string(line) + ": " + msg;
  }
  [[noreturn]] void skip(int line, const std::string& why) { throw SkipRun{located(line, why)}; }

  // ---- DEVICE_FEATURE / DEVICE_EXTENSION, mapped to squall's capabilities.
  void checkFeatures() {
    const rhi::Capabilities& c = dev_.caps();
    static const std::pair<const char*, bool rhi::Capabilities::*> kFeatures[] = {
        {"vertexPipelineStoresAndAtomics", &rhi::Capabilities::vertexStores},
        {"fragmentStoresAndAtomics", &rhi::Capabilities::fragmentStores},
        {"geometryShader", &rhi::Capabilities::geometryShader},
        {"multiDrawIndirect", &rhi::Capabilities::multiDrawIndirect},
        {"drawIndirectFirstInstance", &rhi::Capabilities::drawIndirectFirstInstance},
    };
    for (const auto& [name, line] : s_.features) {
      auto it = std::find_if(std::begin(kFeatures), std::end(kFeatures), [&](const auto& f) { return name == f.first; });
      if (it == std::end(kFeatures)) skip(line, "DEVICE_FEATURE " + name + " has no squall capability to map to");
      if (!(c.*(it->second))) skip(line, "DEVICE_FEATURE " + name + ": this device lacks it");
    }
    for (const auto& [name, line] : s_.extensions) {
      // VK_KHR_shader_terminate_invocation (OpTerminateInvocation, SPV_KHR_terminate_invocation)
      // is taken as supported on every backend: core in Vulkan 1.3, the version squall's Vulkan
      // backend creates on lavapipe, and SPIRV-Cross writes it as GLSL's discard for GL. (On a
      // Vulkan 1.2 driver the backend does not enable the extension; the validation layer, on in
      // every test, would report the module. A capability for it is left to the Vulkan backend.)
      if (name == "VK_KHR_shader_terminate_invocation") continue;
      skip(line, "DEVICE_EXTENSION " + name + " has no squall capability to map to");
    }
  }

  // ---- what the device must do for the pipelines the commands run (from each shader's
  // reflection, by the rhi's own rules: a missing one makes the script skipped, not failed).
  void checkCapabilities() {
    const rhi::Capabilities& c = dev_.caps();
    std::vector<bool> used(s_.pipelines.size(), false);
    for (const Command& cmd : s_.commands) {
      if (cmd.pipeline < 0) continue;
      if (cmd.kind == Command::Compute || cmd.kind == Command::DrawRect || cmd.kind == Command::DrawGrid ||
          cmd.kind == Command::DrawArray)
        used[size_t(cmd.pipeline)] = true;
      if (cmd.kind == Command::Compute && !c.compute) skip(cmd.line, "RUN of a compute pipeline: this device has no compute (Capabilities::compute)");
      if (cmd.kind == Command::DrawArray && !c.linesAndPoints &&
          (cmd.topology == Topology::PointList || cmd.topology == Topology::LineList || cmd.topology == Topology::LineStrip))
        skip(cmd.line, "DRAW_ARRAY of lines or points: this device does not rasterize them (Capabilities::linesAndPoints)");
    }
    reflections_.resize(s_.shaders.size());
    for (size_t i = 0; i < s_.shaders.size(); ++i) {
      const ShaderDecl& sh = s_.shaders[i];
      try {
        rhi::validateSpirv(sh.spirv, sh.name);
        reflections_[i] = rhi::reflectSpirv(sh.spirv, sh.name);
      } catch (const Error& e) {
        throw Error(located(sh.line, e.what()));
      }
    }
    for (size_t p = 0; p < s_.pipelines.size(); ++p) {
      if (!used[p]) continue;
      const PipelineDecl& pd = s_.pipelines[p];
      for (const int si : {pd.vertex, pd.fragment, pd.computeShader}) {
        if (si < 0) continue;
        const rhi::ShaderReflection& r = reflections_[size_t(si)];
        for (const auto& b : r.bindings) {
          const bool stores = !b.readOnly && (b.type == rhi::BindingType::StorageBuffer || b.type == rhi::BindingType::StorageTexture);
          const std::string what = "shader '" + r.name + "' " + (stores ? "writes " : "reads ") + "'" + b.name + "'";
          if (b.type == rhi::BindingType::StorageBuffer && !c.storageBuffers)
            skip(s_.shaders[size_t(si)].line, what + ", a storage buffer: this device has none (Capabilities::storageBuffers)");
          if (stores && r.stage == rhi::kStageVertex && !c.vertexStores)
            skip(s_.shaders[size_t(si)].line, what + ": this device has no stores in vertex shaders (Capabilities::vertexStores)");
          if (stores && r.stage == rhi::kStageFragment && !c.fragmentStores)
            skip(s_.shaders[size_t(si)].line, what + ": this device has no stores in fragment shaders (Capabilities::fragmentStores)");
          if (b.type == rhi::BindingType::StorageTexture) skip(s_.shaders[size_t(si)].line, what + ": storage images are not supported by squall amber");
        }
      }
    }
  }

  // ---- resources
  void createResources() {
    // Each buffer gets the usages its pipelines bind it with (a storage usage on a device without
    // storage buffers is refused by the rhi, so none is asked for without need).
    std::vector<uint32_t> usage(s_.buffers.size(), 0);
    for (const PipelineDecl& p : s_.pipelines) {
      for (const Binding& b : p.bindings)
        if (b.kind == BindKind::Uniform) usage[size_t(b.buffer)] |= rhi::kBufferUniform;
        else if (b.kind == BindKind::Storage) usage[size_t(b.buffer)] |= rhi::kBufferStorage;
      for (const VertexData& v : p.vertexData) usage[size_t(v.buffer)] |= rhi::kBufferVertex;
      if (p.indexBuffer >= 0) usage[size_t(p.indexBuffer)] |= rhi::kBufferIndex;
    }
    buffers_.resize(s_.buffers.size());
    textures_.resize(s_.buffers.size());
    for (size_t i = 0; i < s_.buffers.size(); ++i) {
      const BufferDecl& b = s_.buffers[i];
      try {
        if (!b.isImage()) {
          buffers_[i] = dev_.createBuffer({.size = b.bytes.size(), .usage = usage[i], .name = b.name}, b.bytes);
        } else if (b.width) {
          const rhi::Format f = rhiFormat(b.format);
          const uint32_t caps = dev_.caps().format(f);
          const bool depth = rhi::isDepthFormat(f);
          if (!(caps & (depth ? rhi::kFormatDepthTarget : rhi::kFormatRenderTarget)))
            skip(b.line, std::string("format ") + rhi::formatInfo(f).name + " cannot be an attachment on this device");
          uint32_t texUsage = rhi::kTextureRenderTarget;
          if (caps & rhi::kFormatSampled) texUsage |= rhi::kTextureSampled;
          textures_[i] = dev_.createTexture({.format = f, .width = b.width, .height = b.height, .usage = texUsage, .name = b.name});
          // Defined contents before the first load: colour 0, depth 1.0 (CLEAR_DEPTH's default).
          rhi::CommandList cmd = dev_.commands("amber: initialise " + b.name);
          rhi::RenderPassDesc rp{.name = "initialise " + b.name};
          if (depth) rp.depth = {.texture = textures_[i], .load = rhi::LoadOp::Clear, .clear = 1.0f};
          else rp.colors.push_back({.texture = textures_[i], .load = rhi::LoadOp::Clear});
          cmd.beginRenderPass(rp);
          cmd.endRenderPass();
          dev_.submit(std::move(cmd));
        }
      } catch (const Error& e) {
        throw Error(located(b.line, e.what()));
      }
    }
    samplers_.resize(s_.samplers.size());
    for (size_t i = 0; i < s_.samplers.size(); ++i) samplers_[i] = dev_.createSampler(s_.samplers[i].desc);
    shaders_.resize(s_.shaders.size());
    clearColors_.assign(s_.pipelines.size(), {0, 0, 0, 0});
    clearDepths_.assign(s_.pipelines.size(), 1.0f);
  }

  rhi::Shader shader(int index) {
    rhi::Shader& h = shaders_[size_t(index)];
    if (h) return h;
    const ShaderDecl& d = s_.shaders[size_t(index)];
    try {
      h = dev_.createShader(d.spirv, d.name);
    } catch (const Error& e) {
      // (The CPU backend translates and compiles a script's SPIR-V when it is created: its
      // errors, a construct outside its subset or the compiler's, name the shader.)
      throw Error(located(d.line, e.what()));
    }
    return h;
  }

  rhi::Texture texture(int buffer, int line) {
    const rhi::Texture t = textures_[size_t(buffer)];
    if (!t) throw Error(located(line, "FORMAT buffer '" + s_.buffers[size_t(buffer)].name +
                                          "' has no size: no pipeline binds it as an attachment"));
    return t;
  }

  rhi::VertexFormat vertexFormat(const BufferDecl& b, int line) {
    const DataType& t = b.type;
    if (!t.isStruct() && t.columns == 1) {
      if (t.scalar == Scalar::Float) {
        static const rhi::VertexFormat k[] = {rhi::VertexFormat::Float, rhi::VertexFormat::Float2, rhi::VertexFormat::Float3, rhi::VertexFormat::Float4};
        return k[t.rows - 1];
      }
      if (t.scalar == Scalar::Uint32 && t.rows != 3)
        return t.rows == 1 ? rhi::VertexFormat::Uint : t.rows == 2 ? rhi::VertexFormat::Uint2 : rhi::VertexFormat::Uint4;
      if (t.scalar == Scalar::Int32 && (t.rows == 1 || t.rows == 4)) return t.rows == 1 ? rhi::VertexFormat::Int : rhi::VertexFormat::Int4;
    }
    skip(line, "VERTEX_DATA of type " + t.name + " (squall's vertex formats: float, vec2-4<float>, uint32, vec2/vec4<uint32>, int32, vec4<int32>)");
  }

  // The rhi pipeline of a script pipeline for one kind of draw: DRAW_RECT/DRAW_GRID feed a vec2
  // at location 0 (amber_script.md; README "squall amber"), DRAW_ARRAY the VERTEX_DATA buffers.
  rhi::Pipeline pipeline(int index, bool generated, rhi::Topology topology) {
    const auto key = std::make_tuple(index, generated, int(topology));
    if (auto it = pipelines_.find(key); it != pipelines_.end()) return it->second;
    const PipelineDecl& p = s_.pipelines[size_t(index)];
    rhi::Pipeline h;
    if (p.compute) {
      h = dev_.createPipeline(rhi::ComputePipelineDesc{.compute = shader(p.computeShader), .name = p.name});
    } else {
      rhi::GraphicsPipelineDesc d;
      d.name = p.name;
      d.vertex = shader(p.vertex);
      d.fragment = shader(p.fragment);
      d.topology = topology;
      if (generated) {
        d.vertexLayout.buffers.push_back({.stride = 8});
        d.vertexLayout.attributes.push_back({.location = 0, .format = rhi::VertexFormat::Float2, .offset = 0, .buffer = 0});
      } else {
        for (size_t i = 0; i < p.vertexData.size(); ++i) {
          const VertexData& v = p.vertexData[i];
          const BufferDecl& b = s_.buffers[size_t(v.buffer)];
          d.vertexLayout.buffers.push_back({.stride = b.layout.stride, .perInstance = v.perInstance});
          d.vertexLayout.attributes.push_back({.location = v.location, .format = vertexFormat(b, v.line), .offset = 0, .buffer = uint32_t(i)});
        }
      }
      for (const int c : p.colors) d.colorTargets.push_back({.format = rhiFormat(s_.buffers[size_t(c)].format)});
      const int depth = depthAttachment(index);
      if (depth >= 0 || p.depthTest || p.depthWrite) {
        d.depth.format = rhi::Format::D32F;
        d.depth.test = p.depthTest;
        d.depth.write = p.depthWrite;
        d.depth.compare = p.depthCompare;
      }
      h = dev_.createPipeline(d);
    }
    pipelines_[key] = h;
    return h;
  }

  // The depth attachment's buffer index, or -1 (DEPTH TEST/WRITE on without one bound: a D32
  // attachment of the pipeline's own, as amber creates its default depth buffer).
  int depthAttachment(int index) {
    const PipelineDecl& p = s_.pipelines[size_t(index)];
    if (p.depth >= 0) return p.depth;
    if (!p.depthTest && !p.depthWrite) return -1;
    if (auto it = defaultDepth_.find(index); it != defaultDepth_.end()) return -2;
    rhi::Texture t = dev_.createTexture({.format = rhi::Format::D32F, .width = p.width, .height = p.height,
                                         .usage = rhi::kTextureRenderTarget, .name = p.name + ".depth"});
    hiddenTextures_.push_back(t);
    defaultDepth_[index] = t;
    return -2;
  }
  rhi::Texture depthTexture(int index) {
    const int d = depthAttachment(index);
    if (d >= 0) return textures_[size_t(d)];
    if (d == -2) return defaultDepth_.at(index);
    return {};
  }

  rhi::RenderPassDesc renderPass(int index, bool clear) {
    const PipelineDecl& p = s_.pipelines[size_t(index)];
    rhi::RenderPassDesc rp;
    rp.name = p.name;
    const auto& cc = clearColors_[size_t(index)];
    for (const int c : p.colors)
      rp.colors.push_back({.texture = texture(c, p.line), .load = clear ? rhi::LoadOp::Clear : rhi::LoadOp::Load,
                           .clear = {cc[0], cc[1], cc[2], cc[3]}});
    if (const rhi::Texture d = depthTexture(index))
      rp.depth = {.texture = d, .load = clear ? rhi::LoadOp::Clear : rhi::LoadOp::Load, .clear = clearDepths_[size_t(index)]};
    return rp;
  }

  // Binds every (set, binding) the pipeline's shaders declare to the script's BIND there.
  void bindResources(rhi::CommandList& cmd, int index, rhi::Pipeline h) {
    const PipelineDecl& p = s_.pipelines[size_t(index)];
    for (const rhi::BindingInfo& info : dev_.bindings(h)) {
      const Binding* b = nullptr;
      for (const auto& x : p.bindings)
        if (x.kind != BindKind::Color && x.kind != BindKind::Depth && x.set == info.set && x.binding == info.binding) b = &x;
      const std::string where = "(set " + std::to_string(info.set) + ", binding " + std::to_string(info.binding) + ") '" + info.name + "'";
      if (!b) throw Error(located(p.line, "PIPELINE '" + p.name + "': the shaders declare " + where + ", but nothing is bound there (BIND BUFFER ... DESCRIPTOR_SET " +
                                              std::to_string(info.set) + " BINDING " + std::to_string(info.binding) + ")"));
      const char* want = info.type == rhi::BindingType::UniformBuffer ? "uniform"
                         : info.type == rhi::BindingType::StorageBuffer ? "storage"
                                                                         : "combined_image_sampler";
      const bool ok = (info.type == rhi::BindingType::UniformBuffer && b->kind == BindKind::Uniform) ||
                      (info.type == rhi::BindingType::StorageBuffer && b->kind == BindKind::Storage) ||
                      (info.type == rhi::BindingType::SampledTexture && b->kind == BindKind::CombinedImageSampler);
      if (!ok) throw Error(located(b->line, "BIND: the shaders declare " + where + " as " + want + ", not as the buffer type bound"));
      if (b->kind == BindKind::CombinedImageSampler) {
        if (info.textureType != rhi::TextureType::Tex2D || info.depthCompare)
          skip(b->line, where + ": only sampler2D is supported by squall amber");
        cmd.bindTexture(info.set, info.binding, texture(b->buffer, b->line), samplers_[size_t(b->sampler)]);
      } else {
        cmd.bindBuffer(info.set, info.binding, buffers_[size_t(b->buffer)]);
      }
    }
  }

  rhi::Topology rhiTopology(Topology t) {
    switch (t) {
      case Topology::PointList: return rhi::Topology::Points;
      case Topology::LineList: return rhi::Topology::Lines;
      case Topology::LineStrip: return rhi::Topology::LineStrip;
      case Topology::TriangleStrip: return rhi::Topology::TriangleStrip;
      case Topology::TriangleList:
      case Topology::TriangleFan: return rhi::Topology::Triangles;  // a fan is drawn as its list
    }
    return rhi::Topology::Triangles;
  }

  // ---- commands; a returned string is the failure of an EXPECT.
  std::optional<std::string> execute(const Command& c) {
    switch (c.kind) {
      case Command::SetClearColor:
        // CLEAR_COLOR takes 0-255 per channel (amber_script.md, "Commands").
        for (int i = 0; i < 4; ++i) clearColors_[size_t(c.pipeline)][size_t(i)] = float(c.rgba[size_t(i)] / 255.0);
        return {};
      case Command::SetClearDepth:
        clearDepths_[size_t(c.pipeline)] = c.depth;
        return {};
      case Command::Clear: {
        rhi::CommandList cmd = dev_.commands("amber: CLEAR");
        cmd.beginRenderPass(renderPass(c.pipeline, true));
        cmd.endRenderPass();
        dev_.submit(std::move(cmd));
        return {};
      }
      case Command::Compute: {
        const rhi::Pipeline h = pipeline(c.pipeline, false, rhi::Topology::Triangles);
        rhi::CommandList cmd = dev_.commands("amber: RUN");
        cmd.beginPass(s_.pipelines[size_t(c.pipeline)].name);
        cmd.setPipeline(h);
        bindResources(cmd, c.pipeline, h);
        cmd.dispatch(c.groups[0], c.groups[1], c.groups[2]);
        cmd.endPass();
        dev_.submit(std::move(cmd));
        return {};
      }
      case Command::DrawRect:
      case Command::DrawGrid: drawGenerated(c); return {};
      case Command::DrawArray: drawArray(c); return {};
      case Command::ExpectBuffer: return expectBuffer(c);
      case Command::ExpectImage: return expectImage(c);
      case Command::ExpectEqBuffer:
      case Command::ExpectRmse: return expectCompareBuffers(c);
      case Command::ExpectEmd: return expectHistogramEmd(c);
    }
    return {};
  }

  void draw(const Command& c, rhi::Pipeline h, const std::vector<rhi::Buffer>& vertexBuffers, rhi::Buffer index,
            rhi::IndexType indexType, uint32_t count, uint32_t first) {
    const PipelineDecl& p = s_.pipelines[size_t(c.pipeline)];
    rhi::CommandList cmd = dev_.commands("amber: RUN");
    cmd.beginRenderPass(renderPass(c.pipeline, false));
    cmd.setPipeline(h);
    if (p.viewport) cmd.setViewport(*p.viewport);
    bindResources(cmd, c.pipeline, h);
    for (size_t i = 0; i < vertexBuffers.size(); ++i) cmd.setVertexBuffer(uint32_t(i), vertexBuffers[i]);
    if (index) {
      cmd.setIndexBuffer(index, indexType);
      cmd.drawIndexed(count, c.instances, first);
    } else {
      cmd.draw(count, c.instances, first);
    }
    cmd.endRenderPass();
    dev_.submit(std::move(cmd));
  }

  rhi::Buffer transient(std::span<const std::byte> bytes, uint32_t usage, const char* name) {
    rhi::Buffer b = dev_.createBuffer({.size = bytes.size(), .usage = usage, .name = name}, bytes);
    return b;
  }

  // DRAW_RECT: the rectangle in pixels to NDC (x_ndc = 2 x / width - 1, Vulkan's y down) as a
  // triangle strip of a vec2 per corner. DRAW_GRID: CELLS columns x rows of two triangles each,
  // every triangle starting at its cell's top-left corner, the provoking vertex of flat outputs
  // (amber's draw_grid.amber expects each cell's colour from that corner).
  void drawGenerated(const Command& c) {
    const PipelineDecl& p = s_.pipelines[size_t(c.pipeline)];
    const float W = float(p.width), H = float(p.height);
    auto nx = [&](float x) { return 2.0f * x / W - 1.0f; };
    auto ny = [&](float y) { return 2.0f * y / H - 1.0f; };
    std::vector<float> v;
    rhi::Topology topo = rhi::Topology::TriangleStrip;
    if (c.kind == Command::DrawRect) {
      const float x0 = nx(c.x), x1 = nx(c.x + c.w), y0 = ny(c.y), y1 = ny(c.y + c.h);
      v = {x0, y1, x0, y0, x1, y1, x1, y0};  // amber's order (engine_vulkan.cc, DoDrawRect)
    } else {
      topo = rhi::Topology::Triangles;
      for (uint32_t r = 0; r < c.rows; ++r)
        for (uint32_t col = 0; col < c.columns; ++col) {
          const float x0 = nx(c.x + c.w * float(col) / float(c.columns)), x1 = nx(c.x + c.w * float(col + 1) / float(c.columns));
          const float y0 = ny(c.y + c.h * float(r) / float(c.rows)), y1 = ny(c.y + c.h * float(r + 1) / float(c.rows));
          const float tri[] = {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1};
          v.insert(v.end(), std::begin(tri), std::end(tri));
        }
    }
    const rhi::Pipeline h = pipeline(c.pipeline, true, topo);
    const rhi::Buffer vb = transient(rhi::bytesOf(v), rhi::kBufferVertex, "amber: generated vertices");
    draw(c, h, {vb}, {}, rhi::IndexType::Uint32, uint32_t(v.size() / 2), 0);
    dev_.destroy(vb);
  }

  void drawArray(const Command& c) {
    const PipelineDecl& p = s_.pipelines[size_t(c.pipeline)];
    std::vector<rhi::Buffer> vbs;
    uint64_t vertexCount = ~0ull;
    for (const auto& v : p.vertexData) {
      vbs.push_back(buffers_[size_t(v.buffer)]);
      if (!v.perInstance) vertexCount = std::min(vertexCount, s_.buffers[size_t(v.buffer)].elements);
    }
    const rhi::Pipeline h = pipeline(c.pipeline, false, rhiTopology(c.topology));
    rhi::Buffer index;
    rhi::IndexType indexType = rhi::IndexType::Uint32;
    uint64_t available = vertexCount;
    const BufferDecl* ib = c.indexed ? &s_.buffers[size_t(p.indexBuffer)] : nullptr;
    if (ib) {
      if (ib->layout.stride != scalarSize(ib->type.scalar)) skip(c.line, "INDEX_DATA with padded elements (" + ib->type.name + ")");
      index = buffers_[size_t(p.indexBuffer)];
      indexType = ib->type.scalar == Scalar::Uint16 ? rhi::IndexType::Uint16 : rhi::IndexType::Uint32;
      available = ib->elements;
    }
    // COUNT defaults to the items from START_IDX to the end (amber_script.md, "Run a pipeline").
    if (c.start > available && available != ~0ull)
      throw Error("DRAW_ARRAY: START_IDX " + std::to_string(c.start) + " is beyond the " + std::to_string(available) + " items");
    const uint64_t count = c.count ? *c.count : available - c.start;
    if (available != ~0ull && c.start + count > available)
      throw Error("DRAW_ARRAY: START_IDX " + std::to_string(c.start) + " + COUNT " + std::to_string(count) +
                  " reads past the " + std::to_string(available) + (ib ? " indices" : " vertices"));
    if (c.topology != Topology::TriangleFan) {
      draw(c, h, vbs, index, indexType, uint32_t(count), c.start);
      return;
    }
    // A triangle fan as its triangle list: (v0, v_i, v_i+1) for each i (the fan's first vertex
    // is each triangle's first, as Vulkan numbers a fan's triangles' vertices: i+1, i+2, 0 --
    // the order only matters for flat outputs, which a fan's scripts here do not use).
    std::vector<uint32_t> fan;
    std::vector<uint32_t> source(static_cast<size_t>(count));
    if (ib) {
      const std::vector<std::byte> bytes = dev_.readBuffer(index);
      const uint32_t size = scalarSize(ib->type.scalar);
      for (uint64_t i = 0; i < count; ++i) {
        const std::byte* at = bytes.data() + (c.start + i) * size;
        if (size == 2) {
          uint16_t x;
          std::memcpy(&x, at, 2);
          source[size_t(i)] = x;
        } else {
          std::memcpy(&source[size_t(i)], at, 4);
        }
      }
    } else {
      for (uint64_t i = 0; i < count; ++i) source[size_t(i)] = uint32_t(c.start + i);
    }
    for (size_t i = 1; i + 1 < source.size(); ++i) fan.insert(fan.end(), {source[i], source[i + 1], source[0]});
    if (fan.empty()) return;
    const rhi::Buffer fb = transient(rhi::bytesOf(fan), rhi::kBufferIndex, "amber: triangle fan indices");
    draw(c, h, vbs, fb, rhi::IndexType::Uint32, uint32_t(fan.size()), 0);
    dev_.destroy(fb);
  }

  // The bytes of a buffer or an image as the script sees them (images: tightly packed rows,
  // top row first; 8-bit channels in R, G, B, A order).
  std::vector<std::byte> contents(int buffer, int line) {
    const BufferDecl& b = s_.buffers[size_t(buffer)];
    if (!b.isImage()) return dev_.readBuffer(buffers_[size_t(buffer)]);
    return dev_.readTexture(texture(buffer, line)).bytes;
  }

  // ---- EXPECT <buffer> IDX <offset> [TOLERANCE ...] <cmp> <values>
  std::optional<std::string> expectBuffer(const Command& c) {
    const BufferDecl& b = s_.buffers[size_t(c.buffer)];
    const std::vector<std::byte> bytes = contents(c.buffer, c.line);
    // Where each value lies: data buffers by their layout; float images as packed floats.
    Layout l = b.layout;
    if (b.isImage()) {
      l.components = {{0, Scalar::Float}};
      l.stride = 4;
    }
    const uint64_t element = c.offset / l.stride, within = c.offset % l.stride;
    size_t comp = 0;
    while (comp < l.components.size() && l.components[comp].offset != within) ++comp;
    if (comp == l.components.size()) throw Error("EXPECT: IDX " + std::to_string(c.offset) + " is not at a value");
    std::string first;
    double largest = 0;
    size_t failures = 0;
    for (size_t i = 0; i < c.values.size(); ++i) {
      const size_t k = comp + i;
      const Component& cp = l.components[k % l.components.size()];
      const uint64_t at = (element + k / l.components.size()) * l.stride + cp.offset;
      if (at + scalarSize(cp.scalar) > bytes.size())
        throw Error("EXPECT: value " + std::to_string(i) + " at byte " + std::to_string(at) + " is outside '" + b.name +
                    "' (" + std::to_string(bytes.size()) + " bytes)");
      const Value a = readValue(bytes.data() + at, cp.scalar);
      const Value e = expectedValue(c.values[i], cp.scalar);
      largest = std::max(largest, std::fabs(a.asDouble() - e.asDouble()));
      if (!compareValue(a, e, c.compare, c.tolerances)) {
        ++failures;
        if (first.empty())
          first = "value " + std::to_string(i) + " (byte " + std::to_string(at) + ") is " + valueText(a) + ", expected " +
                  compareName(c.compare) + " " + valueText(e);
      }
    }
    if (!failures) return {};
    return located(c.line, "EXPECT failed: " + c.text + "\n  " + first + "; " + std::to_string(failures) + " of " +
                               std::to_string(c.values.size()) + " values fail; largest difference " + fmt(largest));
  }

  // ---- EXPECT <image> IDX x y SIZE w h [TOLERANCE ...] EQ_RGBA r g b a | EQ_RGB r g b
  // amber's Probe (verifier.cc): 8-bit unorm channels compare as value/255 against expected/255
  // with a default tolerance of 0.002 (kDefaultTexelTolerance); a TOLERANCE of one value applies
  // to every channel, of four to R, G, B, A; a percentage is of the actual value.
  std::optional<std::string> expectImage(const Command& c) {
    const BufferDecl& b = s_.buffers[size_t(c.buffer)];
    const rhi::ImageData img = dev_.readTexture(texture(c.buffer, c.line));
    const bool unorm = b.format != ImageFormat::R32G32B32A32Sfloat && b.format != ImageFormat::D32Sfloat;
    if (b.format == ImageFormat::D32Sfloat) throw Error("EXPECT EQ_RGBA on depth buffer '" + b.name + "'");
    // The parser checked the rectangle when the image's size was known; a FORMAT buffer sized by
    // a pipeline declared after the EXPECT is checked here.
    if (uint64_t(c.px) + c.pw > img.width || uint64_t(c.py) + c.ph > img.height)
      throw Error("EXPECT: the rectangle " + std::to_string(c.px) + "," + std::to_string(c.py) + " size " +
                  std::to_string(c.pw) + "x" + std::to_string(c.ph) + " is outside image '" + b.name + "' (" +
                  std::to_string(img.width) + "x" + std::to_string(img.height) + ")");
    const double scale = unorm ? 255.0 : 1.0;  // messages in the script's units
    double tol[4] = {0.002, 0.002, 0.002, 0.002};
    bool pct[4] = {false, false, false, false};
    for (int i = 0; i < 4 && !c.tolerances.empty(); ++i) {
      const Tolerance& t = c.tolerances.size() == 4 ? c.tolerances[size_t(i)] : c.tolerances[0];
      tol[i] = t.value;
      pct[i] = t.percent;
    }
    const int channels = c.hasAlpha ? 4 : 3;
    size_t bad = 0;
    double largest = 0;
    std::string first;
    for (uint32_t y = c.py; y < c.py + c.ph; ++y)
      for (uint32_t x = c.px; x < c.px + c.pw; ++x) {
        double actual[4];
        const std::byte* t = img.texel(x, y);
        for (int i = 0; i < 4; ++i) {
          if (unorm) actual[i] = double(uint8_t(t[i])) / 255.0;
          else {
            float f;
            std::memcpy(&f, t + 4 * i, 4);
            actual[i] = f;
          }
        }
        bool ok = true;
        for (int i = 0; i < channels; ++i) {
          const double expected = c.rgba[size_t(i)] / scale;
          largest = std::max(largest, std::fabs(actual[i] - expected) * scale);
          if (!withinTolerance(expected, actual[i], tol[i], pct[i])) ok = false;
        }
        if (!ok && bad++ == 0) {
          std::string a, e;
          for (int i = 0; i < channels; ++i) {
            a += (i ? ", " : "") + fmt(actual[i] * scale);
            e += (i ? ", " : "") + fmt(c.rgba[size_t(i)]);
          }
          first = "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") is (" + a + "), expected (" + e + ")";
        }
      }
    if (!bad) return {};
    return located(c.line, "EXPECT failed: " + c.text + "\n  " + first + "; " + std::to_string(bad) + " of " +
                               std::to_string(uint64_t(c.pw) * c.ph) + " pixels differ; largest difference " + fmt(largest) +
                               (unorm ? " (of 255)" : ""));
  }

  // ---- EXPECT a EQ_BUFFER b (every byte equal) / a RMSE_BUFFER b TOLERANCE t: the root mean
  // square of the differences of the values (8-bit image channels in 0-255) at most t.
  std::optional<std::string> expectCompareBuffers(const Command& c) {
    const BufferDecl& a = s_.buffers[size_t(c.buffer)];
    const std::vector<std::byte> x = contents(c.buffer, c.line), y = contents(c.other, c.line);
    if (x.size() != y.size())
      return located(c.line, "EXPECT failed: " + c.text + "\n  the buffers differ in size: " + std::to_string(x.size()) +
                                 " and " + std::to_string(y.size()) + " bytes");
    std::vector<double> va, vb;
    if (a.isImage()) {
      const bool f = a.format == ImageFormat::R32G32B32A32Sfloat || a.format == ImageFormat::D32Sfloat;
      for (size_t i = 0; i < x.size(); i += f ? 4 : 1) {
        va.push_back(f ? readValue(&x[i], Scalar::Float).d : double(uint8_t(x[i])));
        vb.push_back(f ? readValue(&y[i], Scalar::Float).d : double(uint8_t(y[i])));
      }
    } else {
      for (uint64_t e = 0; e < a.elements; ++e)
        for (const Component& cp : a.layout.components) {
          const uint64_t at = e * a.layout.stride + cp.offset;
          va.push_back(readValue(&x[at], cp.scalar).asDouble());
          vb.push_back(readValue(&y[at], cp.scalar).asDouble());
        }
    }
    double sum = 0, largest = 0;
    size_t firstDiff = va.size();
    for (size_t i = 0; i < va.size(); ++i) {
      const double d = va[i] - vb[i];
      sum += d * d;
      largest = std::max(largest, std::fabs(d));
      if (d != 0 && firstDiff == va.size()) firstDiff = i;
    }
    if (c.kind == Command::ExpectEqBuffer) {
      if (firstDiff == va.size() && x == y) return {};
      return located(c.line, "EXPECT failed: " + c.text + "\n  value " + std::to_string(firstDiff) + " is " +
                                 fmt(firstDiff < va.size() ? va[firstDiff] : 0) + ", expected " +
                                 fmt(firstDiff < vb.size() ? vb[firstDiff] : 0) + "; largest difference " + fmt(largest));
    }
    const double rmse = va.empty() ? 0 : std::sqrt(sum / double(va.size()));
    if (rmse <= c.tolerances[0].value) return {};
    return located(c.line, "EXPECT failed: " + c.text + "\n  RMSE " + fmt(rmse) + ", expected at most " +
                               fmt(c.tolerances[0].value) + "; largest difference " + fmt(largest));
  }

  // ---- EXPECT a EQ_HISTOGRAM_EMD_BUFFER b TOLERANCE t (amber's buffer.cc): per channel, the
  // earth mover's distance between the two images' 256-bin histograms, each normalised by its
  // pixel count: the sum over bins of |cumulative difference|, divided by 256 so it lies in
  // 0..1; the largest over R, G, B, A must be at most t.
  std::optional<std::string> expectHistogramEmd(const Command& c) {
    const rhi::ImageData x = dev_.readTexture(texture(c.buffer, c.line)), y = dev_.readTexture(texture(c.other, c.line));
    const size_t nx = size_t(x.width) * x.height, ny = size_t(y.width) * y.height;
    if (!nx || !ny || x.bytes.size() != nx * 4 || y.bytes.size() != ny * 4)
      throw Error("EXPECT EQ_HISTOGRAM_EMD_BUFFER: the images are not 8-bit four-channel images");
    double largest = 0;
    int worst = 0;
    for (int ch = 0; ch < 4; ++ch) {
      std::array<double, 256> hx{}, hy{};
      for (size_t i = 0; i < nx; ++i) hx[uint8_t(x.bytes[i * 4 + size_t(ch)])] += 1.0 / double(nx);
      for (size_t i = 0; i < ny; ++i) hy[uint8_t(y.bytes[i * 4 + size_t(ch)])] += 1.0 / double(ny);
      double carried = 0, cost = 0;
      for (size_t bin = 0; bin < 256; ++bin) {
        carried += hx[bin] - hy[bin];
        cost += std::fabs(carried);
      }
      const double emd = cost / 256.0;
      if (emd > largest) largest = emd, worst = ch;
    }
    if (largest <= c.tolerances[0].value) return {};
    return located(c.line, "EXPECT failed: " + c.text + "\n  histogram EMD " + fmt(largest) + " (channel " + "RGBA"[worst] +
                               "), expected at most " + fmt(c.tolerances[0].value));
  }

  const Script& s_;
  rhi::Device& dev_;
  std::vector<rhi::ShaderReflection> reflections_;
  std::vector<rhi::Buffer> buffers_;
  std::vector<rhi::Texture> textures_;
  std::vector<rhi::Sampler> samplers_;
  std::vector<rhi::Shader> shaders_;
  std::map<std::tuple<int, bool, int>, rhi::Pipeline> pipelines_;
  std::map<int, rhi::Texture> defaultDepth_;
  std::vector<rhi::Texture> hiddenTextures_;
  std::vector<std::array<float, 4>> clearColors_;
  std::vector<float> clearDepths_;
};

}  // namespace

Result run(const Script& script, rhi::Device& device) {
  if (!script.skip.empty()) return {Status::Skipped, script.skip};
  Runner r(script, device);
  return r.run();
}

}  // namespace squall::amber
