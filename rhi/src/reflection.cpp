// SPIR-V validation (SPIRV-Tools) and reflection (SPIRV-Cross) into squall's ShaderReflection.
#include <squall/rhi/reflection.h>

#include <spirv-tools/libspirv.hpp>
#include <spirv_cross/spirv_cross.hpp>

#include <algorithm>
#include <sstream>

namespace squall::rhi {
namespace {

namespace sc = spirv_cross;

// SPIRV-Cross keeps the parsed module protected; reflection needs to see every variable.
class Reflector : public sc::Compiler {
 public:
  using sc::Compiler::Compiler;
  const sc::ParsedIR& parsed() const { return ir; }
};

[[noreturn]] void fail(std::string_view shader, const std::string& what) {
  throw Error("shader '" + std::string(shader) + "': " + what);
}

ScalarType scalarOf(const sc::SPIRType& t) {
  switch (t.basetype) {
    case sc::SPIRType::Float: return ScalarType::Float;
    case sc::SPIRType::Int: return ScalarType::Int;
    case sc::SPIRType::UInt: return ScalarType::Uint;
    default: return ScalarType::Other;
  }
}

TextureType textureTypeOf(const sc::SPIRType& t, std::string_view shader, const std::string& var) {
  switch (t.image.dim) {
    case spv::Dim2D: return t.image.arrayed ? TextureType::Tex2DArray : TextureType::Tex2D;
    case spv::Dim3D: return TextureType::Tex3D;
    case spv::DimCube:
      if (t.image.arrayed) fail(shader, "'" + var + "': cube arrays are not supported");
      return TextureType::Cube;
    default: fail(shader, "'" + var + "': only 2D, 2D array, 3D and cube images are supported");
  }
}

Format storageFormatOf(spv::ImageFormat f) {
  switch (f) {
    case spv::ImageFormatR8: return Format::R8Unorm;
    case spv::ImageFormatR8Snorm: return Format::R8Snorm;
    case spv::ImageFormatRg8: return Format::RG8Unorm;
    case spv::ImageFormatRg8Snorm: return Format::RG8Snorm;
    case spv::ImageFormatRgba8: return Format::RGBA8Unorm;
    case spv::ImageFormatR16f: return Format::R16F;
    case spv::ImageFormatRg16f: return Format::RG16F;
    case spv::ImageFormatRgba16f: return Format::RGBA16F;
    case spv::ImageFormatR11fG11fB10f: return Format::R11G11B10F;
    case spv::ImageFormatR32f: return Format::R32F;
    case spv::ImageFormatRg32f: return Format::RG32F;
    case spv::ImageFormatRgba32f: return Format::RGBA32F;
    case spv::ImageFormatR32ui: return Format::R32Uint;
    case spv::ImageFormatR32i: return Format::R32Sint;
    case spv::ImageFormatRg32ui: return Format::RG32Uint;
    case spv::ImageFormatRgba32ui: return Format::RGBA32Uint;
    default: return Format::Undefined;
  }
}

ShaderStage stageOf(spv::ExecutionModel m, std::string_view shader) {
  switch (m) {
    case spv::ExecutionModelVertex: return kStageVertex;
    case spv::ExecutionModelGeometry: return kStageGeometry;
    case spv::ExecutionModelFragment: return kStageFragment;
    case spv::ExecutionModelGLCompute: return kStageCompute;
    default: fail(shader, "entry point stage is not vertex, geometry, fragment or compute");
  }
}

}  // namespace

const BindingInfo* ShaderReflection::findBinding(std::string_view n) const {
  for (const auto& b : bindings)
    if (b.name == n) return &b;
  return nullptr;
}

void validateSpirv(std::span<const uint32_t> words, std::string_view name) {
  if (words.empty()) fail(name, "empty SPIR-V module");
  if (words[0] != 0x07230203u) fail(name, "not SPIR-V (bad magic number)");
  spvtools::SpirvTools tools(SPV_ENV_VULKAN_1_2);
  std::string messages;
  tools.SetMessageConsumer([&](spv_message_level_t, const char*, const spv_position_t& pos, const char* msg) {
    messages += "\n  word " + std::to_string(pos.index) + ": " + msg;
  });
  if (!tools.Validate(words.data(), words.size())) fail(name, "invalid SPIR-V (spirv-val):" + messages);
}

ShaderReflection reflectSpirv(std::span<const uint32_t> words, std::string_view name) {
  ShaderReflection r;
  r.name = std::string(name);
  try {
    Reflector comp(words.data(), words.size());
    const auto entries = comp.get_entry_points_and_stages();
    if (entries.size() != 1) fail(name, "expected exactly one entry point, found " + std::to_string(entries.size()));
    if (entries[0].name != "main") fail(name, "entry point is '" + entries[0].name + "', expected 'main'");
    r.stage = stageOf(entries[0].execution_model, name);

    const auto active = comp.get_active_interface_variables();
    const sc::ShaderResources res = comp.get_shader_resources(active);
    if (!res.separate_images.empty() || !res.separate_samplers.empty())
      fail(name, "separate texture/sampler objects are not supported; use combined samplers (sampler2D...)");
    if (!res.subpass_inputs.empty() || !res.atomic_counters.empty() || !res.acceleration_structures.empty())
      fail(name, "subpass inputs, atomic counters and acceleration structures are not supported");

    auto add = [&](const sc::Resource& rsrc, BindingType type) {
      BindingInfo b;
      b.name = rsrc.name.empty() ? comp.get_fallback_name(rsrc.id) : rsrc.name;
      b.set = comp.get_decoration(rsrc.id, spv::DecorationDescriptorSet);
      b.binding = comp.get_decoration(rsrc.id, spv::DecorationBinding);
      b.type = type;
      b.stages = r.stage;
      if (b.set >= kMaxBindingSets || b.binding >= kMaxBindingsPerSet)
        fail(name, "'" + b.name + "' uses set " + std::to_string(b.set) + " binding " + std::to_string(b.binding) +
                       "; squall allows sets < " + std::to_string(kMaxBindingSets) + " and bindings < " +
                       std::to_string(kMaxBindingsPerSet));
      const sc::SPIRType& type_ = comp.get_type(rsrc.type_id);
      if (!type_.array.empty()) fail(name, "'" + b.name + "': arrays of resources are not supported");
      if (type == BindingType::UniformBuffer || type == BindingType::StorageBuffer) {
        const sc::SPIRType& base = comp.get_type(rsrc.base_type_id);
        b.minSize = comp.get_declared_struct_size(base);
        if (type == BindingType::StorageBuffer) {
          const auto flags = comp.get_buffer_block_flags(rsrc.id);
          b.readOnly = flags.get(spv::DecorationNonWritable);
          b.writeOnly = flags.get(spv::DecorationNonReadable);
        } else {
          b.readOnly = true;
        }
      } else {
        b.textureType = textureTypeOf(type_, name, b.name);
        b.sampledType = scalarOf(comp.get_type(type_.image.type));
        if (type == BindingType::SampledTexture) {
          b.depthCompare = type_.image.depth;
          b.readOnly = true;
        } else {
          b.readOnly = comp.has_decoration(rsrc.id, spv::DecorationNonWritable);
          b.writeOnly = comp.has_decoration(rsrc.id, spv::DecorationNonReadable);
          b.storageFormat = storageFormatOf(type_.image.format);
          if (type_.image.format != spv::ImageFormatUnknown && b.storageFormat == Format::Undefined)
            fail(name, "'" + b.name + "': storage image format qualifier is not one squall supports");
        }
      }
      for (const auto& other : r.bindings)
        if (other.set == b.set && other.binding == b.binding)
          fail(name, "'" + b.name + "' and '" + other.name + "' share set " + std::to_string(b.set) + " binding " +
                         std::to_string(b.binding));
      r.bindings.push_back(std::move(b));
    };
    for (const auto& x : res.uniform_buffers) add(x, BindingType::UniformBuffer);
    for (const auto& x : res.storage_buffers) add(x, BindingType::StorageBuffer);
    for (const auto& x : res.sampled_images) add(x, BindingType::SampledTexture);
    for (const auto& x : res.storage_images) add(x, BindingType::StorageTexture);
    std::sort(r.bindings.begin(), r.bindings.end(), [](const BindingInfo& a, const BindingInfo& b) {
      return a.set != b.set ? a.set < b.set : a.binding < b.binding;
    });

    if (res.push_constant_buffers.size() > 1) fail(name, "more than one push constant block");
    for (const auto& pc : res.push_constant_buffers)
      r.pushConstantSize = uint32_t(comp.get_declared_struct_size(comp.get_type(pc.base_type_id)));

    auto interface = [&](const sc::SmallVector<sc::Resource>& list, bool perVertexArray) {
      std::vector<InterfaceVariable> out;
      for (const auto& x : list) {
        InterfaceVariable v;
        v.name = x.name;
        if (!comp.has_decoration(x.id, spv::DecorationLocation))
          fail(name, "interface variable '" + x.name + "' has no location");
        v.location = comp.get_decoration(x.id, spv::DecorationLocation);
        const sc::SPIRType& t = comp.get_type(x.type_id);
        v.type = scalarOf(t);
        v.components = t.vecsize;
        uint32_t count = t.columns;
        for (size_t i = perVertexArray ? 1 : 0; i < t.array.size(); ++i) count *= std::max(1u, t.array[i]);
        v.locations = count;
        v.flat = comp.has_decoration(x.id, spv::DecorationFlat);
        out.push_back(std::move(v));
      }
      std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.location < b.location; });
      return out;
    };
    // Geometry inputs are per-vertex arrays (in vec4 v[]): the outer dimension is the vertex.
    r.inputs = interface(res.stage_inputs, r.stage == kStageGeometry);
    r.outputs = interface(res.stage_outputs, false);

    if (r.stage == kStageCompute) {
      for (uint32_t i = 0; i < 3; ++i) r.workgroupSize[i] = comp.get_execution_mode_argument(spv::ExecutionModeLocalSize, i);
      sc::SpecializationConstant x, y, z;
      comp.get_work_group_size_specialization_constants(x, y, z);
      if (x.id || y.id || z.id) fail(name, "specialization-constant workgroup sizes are not supported");
      // Every Workgroup variable of the module (the active-variable set does not list them).
      uint32_t shared = 0;
      comp.parsed().for_each_typed_id<sc::SPIRVariable>([&](uint32_t, const sc::SPIRVariable& var) {
        if (var.storage != spv::StorageClassWorkgroup) return;
        const sc::SPIRType& t = comp.get_type(var.basetype);
        uint32_t bytes = t.basetype == sc::SPIRType::Struct ? uint32_t(comp.get_declared_struct_size(t))
                                                           : t.width / 8 * t.vecsize * t.columns;
        for (auto dim : t.array) bytes *= std::max(1u, dim);
        shared += bytes;
      });
      r.sharedMemoryBytes = shared;
    }
    if (r.stage == kStageGeometry) {
      const auto& modes = comp.get_execution_mode_bitset();
      if (modes.get(spv::ExecutionModeInputPoints)) r.geometryInput = GeometryInput::Points;
      else if (modes.get(spv::ExecutionModeInputLines)) r.geometryInput = GeometryInput::Lines;
      else if (modes.get(spv::ExecutionModeTriangles)) r.geometryInput = GeometryInput::Triangles;
      else fail(name, "geometry input primitive must be points, lines or triangles");
      if (modes.get(spv::ExecutionModeOutputPoints)) r.geometryOutput = GeometryOutput::Points;
      else if (modes.get(spv::ExecutionModeOutputLineStrip)) r.geometryOutput = GeometryOutput::LineStrip;
      else if (modes.get(spv::ExecutionModeOutputTriangleStrip)) r.geometryOutput = GeometryOutput::TriangleStrip;
      r.geometryMaxVertices = comp.get_execution_mode_argument(spv::ExecutionModeOutputVertices);
      r.geometryInvocations = std::max(1u, comp.get_execution_mode_argument(spv::ExecutionModeInvocations));
    }
  } catch (const sc::CompilerError& e) {
    fail(name, std::string("SPIRV-Cross reflection failed: ") + e.what());
  }
  return r;
}

std::string describe(const ShaderReflection& r) {
  std::ostringstream s;
  s << r.name << ": " << stageName(r.stage) << " shader\n";
  for (const auto& b : r.bindings) {
    s << "  set " << b.set << " binding " << b.binding << ": " << toString(b.type) << " '" << b.name << "'";
    if (b.type == BindingType::UniformBuffer || b.type == BindingType::StorageBuffer) s << ", " << b.minSize << " bytes";
    else s << ", " << toString(b.textureType) << (b.depthCompare ? " shadow" : "");
    if (b.type == BindingType::StorageTexture && b.storageFormat != Format::Undefined)
      s << ", " << formatInfo(b.storageFormat).name;
    if (b.type != BindingType::UniformBuffer && b.type != BindingType::SampledTexture)
      s << (b.readOnly ? ", read-only" : b.writeOnly ? ", write-only" : ", read-write");
    s << "\n";
  }
  if (r.pushConstantSize) s << "  push constants: " << r.pushConstantSize << " bytes\n";
  for (const auto& v : r.inputs) s << "  in  location " << v.location << ": '" << v.name << "' x" << v.components << "\n";
  for (const auto& v : r.outputs) s << "  out location " << v.location << ": '" << v.name << "' x" << v.components << "\n";
  if (r.stage == kStageCompute)
    s << "  workgroup " << r.workgroupSize[0] << "x" << r.workgroupSize[1] << "x" << r.workgroupSize[2]
      << ", shared " << r.sharedMemoryBytes << " bytes\n";
  if (r.stage == kStageGeometry) s << "  max vertices " << r.geometryMaxVertices << "\n";
  return s.str();
}

}  // namespace squall::rhi
