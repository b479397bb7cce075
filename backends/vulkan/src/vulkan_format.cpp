// squall Vulkan backend — formats, enum mappings and the format capabilities report.
#include "vulkan_internal.h"

namespace squall::backends::vulkan {

using rhi::Format;

VkFormat toVk(Format f) {
  switch (f) {
    case Format::Undefined: return VK_FORMAT_UNDEFINED;
    case Format::R8Unorm: return VK_FORMAT_R8_UNORM;
    case Format::R8Snorm: return VK_FORMAT_R8_SNORM;
    case Format::RG8Unorm: return VK_FORMAT_R8G8_UNORM;
    case Format::RG8Snorm: return VK_FORMAT_R8G8_SNORM;
    case Format::RGBA8Unorm: return VK_FORMAT_R8G8B8A8_UNORM;
    case Format::RGBA8Srgb: return VK_FORMAT_R8G8B8A8_SRGB;
    case Format::R16F: return VK_FORMAT_R16_SFLOAT;
    case Format::RG16F: return VK_FORMAT_R16G16_SFLOAT;
    case Format::RGBA16F: return VK_FORMAT_R16G16B16A16_SFLOAT;
    case Format::R11G11B10F: return VK_FORMAT_B10G11R11_UFLOAT_PACK32;
    case Format::R32F: return VK_FORMAT_R32_SFLOAT;
    case Format::RG32F: return VK_FORMAT_R32G32_SFLOAT;
    case Format::RGBA32F: return VK_FORMAT_R32G32B32A32_SFLOAT;
    case Format::R32Uint: return VK_FORMAT_R32_UINT;
    case Format::R32Sint: return VK_FORMAT_R32_SINT;
    case Format::RG32Uint: return VK_FORMAT_R32G32_UINT;
    case Format::RGBA32Uint: return VK_FORMAT_R32G32B32A32_UINT;
    case Format::D16Unorm: return VK_FORMAT_D16_UNORM;
    case Format::D32F: return VK_FORMAT_D32_SFLOAT;
    case Format::Count: break;
  }
  return VK_FORMAT_UNDEFINED;
}

VkImageAspectFlags aspectOf(Format f) {
  return (f == Format::D16Unorm || f == Format::D32F) ? VK_IMAGE_ASPECT_DEPTH_BIT
                                                      : VK_IMAGE_ASPECT_COLOR_BIT;
}

VkFormat toVk(rhi::VertexFormat f) {
  using rhi::VertexFormat;
  switch (f) {
    case VertexFormat::Float: return VK_FORMAT_R32_SFLOAT;
    case VertexFormat::Float2: return VK_FORMAT_R32G32_SFLOAT;
    case VertexFormat::Float3: return VK_FORMAT_R32G32B32_SFLOAT;
    case VertexFormat::Float4: return VK_FORMAT_R32G32B32A32_SFLOAT;
    case VertexFormat::UByte4Norm: return VK_FORMAT_R8G8B8A8_UNORM;
    case VertexFormat::Uint: return VK_FORMAT_R32_UINT;
    case VertexFormat::Uint2: return VK_FORMAT_R32G32_UINT;
    case VertexFormat::Uint4: return VK_FORMAT_R32G32B32A32_UINT;
    case VertexFormat::Int: return VK_FORMAT_R32_SINT;
    case VertexFormat::Int4: return VK_FORMAT_R32G32B32A32_SINT;
  }
  return VK_FORMAT_UNDEFINED;
}

VkCompareOp toVk(rhi::CompareOp op) {
  using rhi::CompareOp;
  switch (op) {
    case CompareOp::Never: return VK_COMPARE_OP_NEVER;
    case CompareOp::Less: return VK_COMPARE_OP_LESS;
    case CompareOp::Equal: return VK_COMPARE_OP_EQUAL;
    case CompareOp::LessEqual: return VK_COMPARE_OP_LESS_OR_EQUAL;
    case CompareOp::Greater: return VK_COMPARE_OP_GREATER;
    case CompareOp::NotEqual: return VK_COMPARE_OP_NOT_EQUAL;
    case CompareOp::GreaterEqual: return VK_COMPARE_OP_GREATER_OR_EQUAL;
    case CompareOp::Always: return VK_COMPARE_OP_ALWAYS;
  }
  return VK_COMPARE_OP_ALWAYS;
}

VkBlendFactor toVk(rhi::BlendFactor f) {
  using rhi::BlendFactor;
  switch (f) {
    case BlendFactor::Zero: return VK_BLEND_FACTOR_ZERO;
    case BlendFactor::One: return VK_BLEND_FACTOR_ONE;
    case BlendFactor::SrcColor: return VK_BLEND_FACTOR_SRC_COLOR;
    case BlendFactor::OneMinusSrcColor: return VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR;
    case BlendFactor::DstColor: return VK_BLEND_FACTOR_DST_COLOR;
    case BlendFactor::OneMinusDstColor: return VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR;
    case BlendFactor::SrcAlpha: return VK_BLEND_FACTOR_SRC_ALPHA;
    case BlendFactor::OneMinusSrcAlpha: return VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    case BlendFactor::DstAlpha: return VK_BLEND_FACTOR_DST_ALPHA;
    case BlendFactor::OneMinusDstAlpha: return VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA;
  }
  return VK_BLEND_FACTOR_ONE;
}

VkBlendOp toVk(rhi::BlendOp op) {
  using rhi::BlendOp;
  switch (op) {
    case BlendOp::Add: return VK_BLEND_OP_ADD;
    case BlendOp::Subtract: return VK_BLEND_OP_SUBTRACT;
    case BlendOp::ReverseSubtract: return VK_BLEND_OP_REVERSE_SUBTRACT;
    case BlendOp::Min: return VK_BLEND_OP_MIN;
    case BlendOp::Max: return VK_BLEND_OP_MAX;
  }
  return VK_BLEND_OP_ADD;
}

VkPrimitiveTopology toVk(rhi::Topology t) {
  using rhi::Topology;
  switch (t) {
    case Topology::Triangles: return VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    case Topology::TriangleStrip: return VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP;
    case Topology::Lines: return VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
    case Topology::LineStrip: return VK_PRIMITIVE_TOPOLOGY_LINE_STRIP;
    case Topology::Points: return VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
  }
  return VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
}

VkCullModeFlags toVk(rhi::CullMode c) {
  using rhi::CullMode;
  switch (c) {
    case CullMode::None: return VK_CULL_MODE_NONE;
    case CullMode::Front: return VK_CULL_MODE_FRONT_BIT;
    case CullMode::Back: return VK_CULL_MODE_BACK_BIT;
  }
  return VK_CULL_MODE_NONE;
}

VkFrontFace toVk(rhi::FrontFace f) {
  return f == rhi::FrontFace::Clockwise ? VK_FRONT_FACE_CLOCKWISE : VK_FRONT_FACE_COUNTER_CLOCKWISE;
}

VkFilter toVkFilter(rhi::Filter f) {
  return f == rhi::Filter::Linear ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
}

VkSamplerMipmapMode toVkMipmap(rhi::Filter f) {
  return f == rhi::Filter::Linear ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
}

VkSamplerAddressMode toVk(rhi::AddressMode a) {
  using rhi::AddressMode;
  switch (a) {
    case AddressMode::Repeat: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
    case AddressMode::ClampToEdge: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    case AddressMode::MirroredRepeat: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
  }
  return VK_SAMPLER_ADDRESS_MODE_REPEAT;
}

VkDescriptorType toVk(rhi::BindingType t) {
  using rhi::BindingType;
  switch (t) {
    case BindingType::UniformBuffer: return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    case BindingType::StorageBuffer: return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    case BindingType::SampledTexture: return VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    case BindingType::StorageTexture: return VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  }
  return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
}

VkShaderStageFlags toVkStages(uint32_t s) {
  VkShaderStageFlags f = 0;
  if (s & rhi::kStageVertex) f |= VK_SHADER_STAGE_VERTEX_BIT;
  if (s & rhi::kStageGeometry) f |= VK_SHADER_STAGE_GEOMETRY_BIT;
  if (s & rhi::kStageFragment) f |= VK_SHADER_STAGE_FRAGMENT_BIT;
  if (s & rhi::kStageCompute) f |= VK_SHADER_STAGE_COMPUTE_BIT;
  return f;
}

VkPipelineStageFlags toVkPipelineStages(uint32_t s) {
  VkPipelineStageFlags f = 0;
  if (s & rb::kStageDrawIndirect) f |= VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT;
  if (s & rb::kStageVertexInput) f |= VK_PIPELINE_STAGE_VERTEX_INPUT_BIT;
  if (s & rb::kStageVertexShader) f |= VK_PIPELINE_STAGE_VERTEX_SHADER_BIT;
  if (s & rb::kStageGeometryShader) f |= VK_PIPELINE_STAGE_GEOMETRY_SHADER_BIT;
  if (s & rb::kStageFragmentShader) f |= VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  if (s & rb::kStageDepthTests)
    f |= VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  if (s & rb::kStageColorOutput) f |= VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  if (s & rb::kStageComputeShader) f |= VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
  if (s & rb::kStageTransfer) f |= VK_PIPELINE_STAGE_TRANSFER_BIT;
  if (s & rb::kStageHost) f |= VK_PIPELINE_STAGE_HOST_BIT;
  return f;
}

VkAccessFlags toVkAccess(uint32_t a) {
  VkAccessFlags f = 0;
  if (a & rb::kAccessIndirectRead) f |= VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
  if (a & rb::kAccessIndexRead) f |= VK_ACCESS_INDEX_READ_BIT;
  if (a & rb::kAccessVertexRead) f |= VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT;
  if (a & rb::kAccessUniformRead) f |= VK_ACCESS_UNIFORM_READ_BIT;
  if (a & rb::kAccessShaderRead) f |= VK_ACCESS_SHADER_READ_BIT;
  if (a & rb::kAccessShaderWrite) f |= VK_ACCESS_SHADER_WRITE_BIT;
  if (a & rb::kAccessColorRead) f |= VK_ACCESS_COLOR_ATTACHMENT_READ_BIT;
  if (a & rb::kAccessColorWrite) f |= VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  if (a & rb::kAccessDepthRead) f |= VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
  if (a & rb::kAccessDepthWrite) f |= VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
  if (a & rb::kAccessTransferRead) f |= VK_ACCESS_TRANSFER_READ_BIT;
  if (a & rb::kAccessTransferWrite) f |= VK_ACCESS_TRANSFER_WRITE_BIT;
  if (a & rb::kAccessHostRead) f |= VK_ACCESS_HOST_READ_BIT;
  if (a & rb::kAccessHostWrite) f |= VK_ACCESS_HOST_WRITE_BIT;
  return f;
}

// Honest per-format capabilities from the optimal-tiling features (all squall textures are
// optimally tiled).
void fillFormatCaps(const Context& ctx, rhi::Capabilities& caps) {
  for (size_t i = 1; i < rhi::kFormatCount; ++i) {
    const VkFormat vf = toVk(static_cast<Format>(i));
    VkFormatProperties props{};
    vkGetPhysicalDeviceFormatProperties(ctx.physical, vf, &props);
    const VkFormatFeatureFlags t = props.optimalTilingFeatures;
    // Every texture is also a copy source and destination.
    if (!(t & VK_FORMAT_FEATURE_TRANSFER_SRC_BIT) || !(t & VK_FORMAT_FEATURE_TRANSFER_DST_BIT)) {
      caps.formats[i] = 0;
      continue;
    }
    uint32_t c = 0;
    if (t & VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT) c |= rhi::kFormatSampled;
    if (t & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) c |= rhi::kFormatFilter;
    if (t & VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT) c |= rhi::kFormatStorage;
    if (t & VK_FORMAT_FEATURE_STORAGE_IMAGE_ATOMIC_BIT) c |= rhi::kFormatStorageAtomic;
    if (t & VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT) c |= rhi::kFormatRenderTarget;
    if (t & VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT) c |= rhi::kFormatBlend;
    if (t & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT) c |= rhi::kFormatDepthTarget;
    caps.formats[i] = c;
  }
}

VkImageLayout toVk(rb::Layout layout) {
  switch (layout) {
    case rb::Layout::Undefined: return VK_IMAGE_LAYOUT_UNDEFINED;
    case rb::Layout::General: return VK_IMAGE_LAYOUT_GENERAL;
    case rb::Layout::ColorAttachment: return VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    case rb::Layout::DepthAttachment: return VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    case rb::Layout::ShaderRead: return VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    case rb::Layout::TransferSrc: return VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    case rb::Layout::TransferDst: return VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  }
  return VK_IMAGE_LAYOUT_GENERAL;
}

}  // namespace squall::backends::vulkan
