#include <squall/rhi/reflection.h>
#include <squall/rhi/types.h>

namespace squall::rhi {

const FormatInfo& formatInfo(Format f) {
  static const FormatInfo table[kFormatCount] = {
      {"Undefined", 0, 0, FormatKind::None},
      {"R8Unorm", 1, 1, FormatKind::Unorm},
      {"R8Snorm", 1, 1, FormatKind::Snorm},
      {"RG8Unorm", 2, 2, FormatKind::Unorm},
      {"RG8Snorm", 2, 2, FormatKind::Snorm},
      {"RGBA8Unorm", 4, 4, FormatKind::Unorm},
      {"RGBA8Srgb", 4, 4, FormatKind::Srgb},
      {"R16F", 2, 1, FormatKind::Float},
      {"RG16F", 4, 2, FormatKind::Float},
      {"RGBA16F", 8, 4, FormatKind::Float},
      {"R11G11B10F", 4, 3, FormatKind::PackedFloat},
      {"R32F", 4, 1, FormatKind::Float},
      {"RG32F", 8, 2, FormatKind::Float},
      {"RGBA32F", 16, 4, FormatKind::Float},
      {"R32Uint", 4, 1, FormatKind::Uint},
      {"R32Sint", 4, 1, FormatKind::Sint},
      {"RG32Uint", 8, 2, FormatKind::Uint},
      {"RGBA32Uint", 16, 4, FormatKind::Uint},
      {"D16Unorm", 2, 1, FormatKind::Depth},
      {"D32F", 4, 1, FormatKind::Depth},
  };
  const auto i = static_cast<size_t>(f);
  return table[i < kFormatCount ? i : 0];
}

const char* toString(TextureType t) {
  switch (t) {
    case TextureType::Tex2D: return "2D";
    case TextureType::Tex2DArray: return "2D array";
    case TextureType::Tex3D: return "3D";
    case TextureType::Cube: return "cube";
  }
  return "?";
}

const char* toString(VertexFormat f) {
  switch (f) {
    case VertexFormat::Float: return "float";
    case VertexFormat::Float2: return "vec2";
    case VertexFormat::Float3: return "vec3";
    case VertexFormat::Float4: return "vec4";
    case VertexFormat::UByte4Norm: return "ubyte4norm";
    case VertexFormat::Uint: return "uint";
    case VertexFormat::Uint2: return "uvec2";
    case VertexFormat::Uint4: return "uvec4";
    case VertexFormat::Int: return "int";
    case VertexFormat::Int4: return "ivec4";
  }
  return "?";
}

const char* stageName(ShaderStage s) {
  switch (s) {
    case kStageVertex: return "vertex";
    case kStageGeometry: return "geometry";
    case kStageFragment: return "fragment";
    case kStageCompute: return "compute";
  }
  return "?";
}

const char* toString(BindingType t) {
  switch (t) {
    case BindingType::UniformBuffer: return "uniform buffer";
    case BindingType::StorageBuffer: return "storage buffer";
    case BindingType::SampledTexture: return "sampled texture";
    case BindingType::StorageTexture: return "storage texture";
  }
  return "?";
}

}  // namespace squall::rhi
