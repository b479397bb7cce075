// squall Vulkan backend — shader modules, descriptor set layouts, pipeline layouts, pipelines.
#include "vulkan_internal.h"

#include <algorithm>

namespace squall::backends::vulkan {

VulkanShader::~VulkanShader() {
  if (module) vkDestroyShaderModule(ctx->device, module, nullptr);
}

VulkanPipeline::~VulkanPipeline() {
  VkDevice d = ctx->device;
  if (pipeline) vkDestroyPipeline(d, pipeline, nullptr);
  if (layout) vkDestroyPipelineLayout(d, layout, nullptr);
  for (VkDescriptorSetLayout l : setLayouts)
    if (l) vkDestroyDescriptorSetLayout(d, l, nullptr);
}

std::unique_ptr<rb::ShaderObject> createShader(const std::shared_ptr<Context>& ctx,
                                               std::span<const uint32_t> words,
                                               const rhi::ShaderReflection& reflection) {
  auto s = std::make_unique<VulkanShader>();
  s->ctx = ctx;
  s->name = reflection.name;
  switch (reflection.stage) {
    case rhi::kStageVertex: s->stage = VK_SHADER_STAGE_VERTEX_BIT; break;
    case rhi::kStageGeometry: s->stage = VK_SHADER_STAGE_GEOMETRY_BIT; break;
    case rhi::kStageFragment: s->stage = VK_SHADER_STAGE_FRAGMENT_BIT; break;
    case rhi::kStageCompute: s->stage = VK_SHADER_STAGE_COMPUTE_BIT; break;
  }
  VkShaderModuleCreateInfo ci = vkStruct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
  ci.codeSize = words.size() * sizeof(uint32_t);
  ci.pCode = words.data();
  check(vkCreateShaderModule(ctx->device, &ci, nullptr, &s->module), "vkCreateShaderModule",
        describeObject("shader", reflection.name));
  ctx->name(VK_OBJECT_TYPE_SHADER_MODULE, s->module, reflection.name);
  return s;
}

namespace {

// Set layouts (0..max set used; gaps get empty layouts) and the pipeline layout.
void createLayouts(VulkanPipeline& p, std::span<const rhi::BindingInfo> bindings,
                   VkShaderStageFlags allStages, uint32_t pushConstantSize, const std::string& what) {
  Context& ctx = *p.ctx;
  p.bindings.assign(bindings.begin(), bindings.end());
  std::sort(p.bindings.begin(), p.bindings.end(), [](const rhi::BindingInfo& a, const rhi::BindingInfo& b) {
    return a.set != b.set ? a.set < b.set : a.binding < b.binding;
  });
  uint32_t setCount = 0;
  for (const auto& b : p.bindings) setCount = std::max(setCount, b.set + 1);

  std::vector<VkDescriptorSetLayoutBinding> lb;
  for (uint32_t set = 0; set < setCount; ++set) {
    lb.clear();
    for (const auto& b : p.bindings) {
      if (b.set != set) continue;
      VkDescriptorSetLayoutBinding x{};
      x.binding = b.binding;
      x.descriptorType = toVk(b.type);
      x.descriptorCount = 1;
      x.stageFlags = b.stages ? toVkStages(b.stages) & allStages : allStages;
      if (!x.stageFlags) x.stageFlags = allStages;
      lb.push_back(x);
    }
    VkDescriptorSetLayoutCreateInfo ci = vkStruct<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    ci.bindingCount = static_cast<uint32_t>(lb.size());
    ci.pBindings = lb.data();
    VkDescriptorSetLayout l = VK_NULL_HANDLE;
    check(vkCreateDescriptorSetLayout(ctx.device, &ci, nullptr, &l), "vkCreateDescriptorSetLayout", what);
    p.setLayouts.push_back(l);
    if (ctx.debugNames && !p.name.empty())
      ctx.name(VK_OBJECT_TYPE_DESCRIPTOR_SET_LAYOUT, l, p.name + ".set" + std::to_string(set));
  }

  VkPushConstantRange range{};
  range.stageFlags = allStages;
  range.offset = 0;
  range.size = (pushConstantSize + 3u) & ~3u;
  p.pushStages = pushConstantSize ? allStages : 0;

  VkPipelineLayoutCreateInfo ci = vkStruct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
  ci.setLayoutCount = static_cast<uint32_t>(p.setLayouts.size());
  ci.pSetLayouts = p.setLayouts.data();
  ci.pushConstantRangeCount = pushConstantSize ? 1 : 0;
  ci.pPushConstantRanges = &range;
  check(vkCreatePipelineLayout(ctx.device, &ci, nullptr, &p.layout), "vkCreatePipelineLayout", what);
  ctx.name(VK_OBJECT_TYPE_PIPELINE_LAYOUT, p.layout, p.name);
}

VkPipelineShaderStageCreateInfo stageInfo(const VulkanShader* s) {
  VkPipelineShaderStageCreateInfo si = vkStruct<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
  si.stage = s->stage;
  si.module = s->module;
  si.pName = "main";
  return si;
}

}  // namespace

std::unique_ptr<rb::PipelineObject> createGraphicsPipeline(
    const std::shared_ptr<Context>& ctx, const rhi::GraphicsPipelineDesc& desc, VulkanShader* vs,
    VulkanShader* gs, VulkanShader* fs, std::span<const rhi::BindingInfo> bindings,
    uint32_t pushConstantSize) {
  const std::string what = describeObject("pipeline", desc.name);
  auto p = std::make_unique<VulkanPipeline>();
  p->ctx = ctx;
  p->name = desc.name;
  p->bindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  VkShaderStageFlags allStages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  if (gs) allStages |= VK_SHADER_STAGE_GEOMETRY_BIT;
  createLayouts(*p, bindings, allStages, pushConstantSize, what);

  std::vector<VkPipelineShaderStageCreateInfo> stages;
  stages.push_back(stageInfo(vs));
  if (gs) stages.push_back(stageInfo(gs));
  if (fs) stages.push_back(stageInfo(fs));

  std::vector<VkVertexInputBindingDescription> vbind;
  for (size_t i = 0; i < desc.vertexLayout.buffers.size(); ++i) {
    const auto& b = desc.vertexLayout.buffers[i];
    vbind.push_back({static_cast<uint32_t>(i), b.stride,
                     b.perInstance ? VK_VERTEX_INPUT_RATE_INSTANCE : VK_VERTEX_INPUT_RATE_VERTEX});
  }
  std::vector<VkVertexInputAttributeDescription> vattr;
  for (const auto& a : desc.vertexLayout.attributes) vattr.push_back({a.location, a.buffer, toVk(a.format), a.offset});
  VkPipelineVertexInputStateCreateInfo vi = vkStruct<VkPipelineVertexInputStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO);
  vi.vertexBindingDescriptionCount = static_cast<uint32_t>(vbind.size());
  vi.pVertexBindingDescriptions = vbind.data();
  vi.vertexAttributeDescriptionCount = static_cast<uint32_t>(vattr.size());
  vi.pVertexAttributeDescriptions = vattr.data();

  VkPipelineInputAssemblyStateCreateInfo ia = vkStruct<VkPipelineInputAssemblyStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO);
  ia.topology = toVk(desc.topology);

  VkPipelineViewportStateCreateInfo vp = vkStruct<VkPipelineViewportStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO);
  vp.viewportCount = 1;
  vp.scissorCount = 1;

  VkPipelineRasterizationStateCreateInfo rs = vkStruct<VkPipelineRasterizationStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO);
  rs.polygonMode = VK_POLYGON_MODE_FILL;
  rs.cullMode = toVk(desc.cull);
  rs.frontFace = toVk(desc.frontFace);
  rs.depthBiasEnable = (desc.depth.biasConstant != 0.0f || desc.depth.biasSlope != 0.0f) ? VK_TRUE : VK_FALSE;
  rs.depthBiasConstantFactor = desc.depth.biasConstant;
  rs.depthBiasSlopeFactor = desc.depth.biasSlope;
  rs.lineWidth = 1.0f;

  VkPipelineMultisampleStateCreateInfo ms = vkStruct<VkPipelineMultisampleStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO);
  ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;

  const bool hasDepth = desc.depth.format != rhi::Format::Undefined;
  VkPipelineDepthStencilStateCreateInfo ds = vkStruct<VkPipelineDepthStencilStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO);
  ds.depthTestEnable = hasDepth && desc.depth.test ? VK_TRUE : VK_FALSE;
  ds.depthWriteEnable = hasDepth && desc.depth.write ? VK_TRUE : VK_FALSE;
  ds.depthCompareOp = toVk(desc.depth.compare);
  ds.minDepthBounds = 0.0f;
  ds.maxDepthBounds = 1.0f;

  std::vector<VkPipelineColorBlendAttachmentState> blends;
  std::vector<VkFormat> colorFormats;
  for (const auto& t : desc.colorTargets) {
    VkPipelineColorBlendAttachmentState a{};
    a.blendEnable = t.blend.enabled ? VK_TRUE : VK_FALSE;
    a.srcColorBlendFactor = toVk(t.blend.srcColor);
    a.dstColorBlendFactor = toVk(t.blend.dstColor);
    a.colorBlendOp = toVk(t.blend.colorOp);
    a.srcAlphaBlendFactor = toVk(t.blend.srcAlpha);
    a.dstAlphaBlendFactor = toVk(t.blend.dstAlpha);
    a.alphaBlendOp = toVk(t.blend.alphaOp);
    a.colorWriteMask = t.blend.writeMask & 0xFu;  // R=1, G=2, B=4, A=8 as in Vulkan
    blends.push_back(a);
    colorFormats.push_back(toVk(t.format));
  }
  VkPipelineColorBlendStateCreateInfo cb = vkStruct<VkPipelineColorBlendStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO);
  cb.attachmentCount = static_cast<uint32_t>(blends.size());
  cb.pAttachments = blends.data();

  const VkDynamicState dynamic[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dy = vkStruct<VkPipelineDynamicStateCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO);
  dy.dynamicStateCount = 2;
  dy.pDynamicStates = dynamic;

  VkPipelineRenderingCreateInfo ri = vkStruct<VkPipelineRenderingCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO);
  ri.colorAttachmentCount = static_cast<uint32_t>(colorFormats.size());
  ri.pColorAttachmentFormats = colorFormats.data();
  ri.depthAttachmentFormat = hasDepth ? toVk(desc.depth.format) : VK_FORMAT_UNDEFINED;
  ri.stencilAttachmentFormat = VK_FORMAT_UNDEFINED;

  VkGraphicsPipelineCreateInfo ci = vkStruct<VkGraphicsPipelineCreateInfo>(VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO);
  ci.pNext = &ri;
  ci.stageCount = static_cast<uint32_t>(stages.size());
  ci.pStages = stages.data();
  ci.pVertexInputState = &vi;
  ci.pInputAssemblyState = &ia;
  ci.pViewportState = &vp;
  ci.pRasterizationState = &rs;
  ci.pMultisampleState = &ms;
  ci.pDepthStencilState = &ds;
  ci.pColorBlendState = &cb;
  ci.pDynamicState = &dy;
  ci.layout = p->layout;
  check(vkCreateGraphicsPipelines(ctx->device, VK_NULL_HANDLE, 1, &ci, nullptr, &p->pipeline),
        "vkCreateGraphicsPipelines", what);
  ctx->name(VK_OBJECT_TYPE_PIPELINE, p->pipeline, desc.name);
  return p;
}

std::unique_ptr<rb::PipelineObject> createComputePipeline(
    const std::shared_ptr<Context>& ctx, const rhi::ComputePipelineDesc& desc, VulkanShader* cs,
    std::span<const rhi::BindingInfo> bindings, uint32_t pushConstantSize) {
  const std::string what = describeObject("pipeline", desc.name);
  auto p = std::make_unique<VulkanPipeline>();
  p->ctx = ctx;
  p->name = desc.name;
  p->bindPoint = VK_PIPELINE_BIND_POINT_COMPUTE;
  createLayouts(*p, bindings, VK_SHADER_STAGE_COMPUTE_BIT, pushConstantSize, what);

  VkComputePipelineCreateInfo ci = vkStruct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
  ci.stage = stageInfo(cs);
  ci.layout = p->layout;
  check(vkCreateComputePipelines(ctx->device, VK_NULL_HANDLE, 1, &ci, nullptr, &p->pipeline),
        "vkCreateComputePipelines", what);
  ctx->name(VK_OBJECT_TYPE_PIPELINE, p->pipeline, desc.name);
  return p;
}

}  // namespace squall::backends::vulkan
