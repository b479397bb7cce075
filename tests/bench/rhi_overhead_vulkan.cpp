// The rhi's own cost against raw Vulkan: the same instance, device, queue and SPIR-V, driven once
// through squall's rhi (validation, hazard tracking, the Vulkan backend) and once through vkCmd*
// calls written by hand.
//
//   Draws/N        N draws of one small triangle into a 64x64 RGBA8 render pass, submit, wait
//   Dispatches/N   N dependent 1x1x1 dispatches (push constant per dispatch), submit, wait
//   RecordDraws/N  recording only, no submit: the rhi's CommandList against a command buffer
//
// Each is reported as items_per_second (draws or dispatches per second), from wall-clock time;
// "CPU" is this thread's CPU time (the rhi's own cost shows there; lavapipe executes on its own
// threads). The validation layer is off. Run:
//   squall_bench_rhi_overhead --benchmark_min_time=0.5 --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
// The Device recycles command storage and transient upload buffers across lists, so the
// steady state has no allocation per list (before it did, N=10000 paid ~1000 page faults per
// iteration when glibc returned the storage to the kernel).
#include <squall/backends.h>
#include <squall/backends/vulkan_native.h>
#include <squall/rhi/device.h>
#include <squall/shaders.h>

#include "rhi_side.h"

#include <benchmark/benchmark.h>
#include <vulkan/vulkan.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>


namespace {

using namespace squall;
using namespace squall::bench;



void vk(VkResult r, const char* what) {
  if (r != VK_SUCCESS) throw std::runtime_error(std::string(what) + " failed: " + std::to_string(r));
}

// ---------------------------------------------------------------------------------------------
// The rhi side.
// ---------------------------------------------------------------------------------------------
// The raw side: its own objects on the rhi's device.
struct RawSide {
  backends::vulkan::NativeHandles h{};
  VkPhysicalDeviceMemoryProperties memProps{};
  VkCommandPool pool = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  // Graphics.
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory imageMemory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkShaderModule vs = VK_NULL_HANDLE, fs = VK_NULL_HANDLE, cs = VK_NULL_HANDLE;
  VkPipelineLayout triangleLayout = VK_NULL_HANDLE;
  VkPipeline triangle = VK_NULL_HANDLE;
  // Compute.
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory bufferMemory = VK_NULL_HANDLE;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkDescriptorPool descriptorPool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
  VkPipelineLayout touchLayout = VK_NULL_HANDLE;
  VkPipeline touch = VK_NULL_HANDLE;
  PFN_vkCmdBeginRendering beginRendering = nullptr;
  PFN_vkCmdEndRendering endRendering = nullptr;

  uint32_t memoryType(uint32_t bits) const {
    for (uint32_t i = 0; i < memProps.memoryTypeCount; ++i)
      if ((bits & (1u << i)) && (memProps.memoryTypes[i].propertyFlags & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)) return i;
    for (uint32_t i = 0; i < memProps.memoryTypeCount; ++i)
      if (bits & (1u << i)) return i;
    throw std::runtime_error("no memory type");
  }

  VkShaderModule module(const char* name) const {
    auto words = spirv(name);
    VkShaderModuleCreateInfo ci{};
    ci.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
    ci.codeSize = words.size() * 4;
    ci.pCode = words.data();
    VkShaderModule m = VK_NULL_HANDLE;
    vk(vkCreateShaderModule(h.device, &ci, nullptr, &m), "vkCreateShaderModule");
    return m;
  }

  explicit RawSide(rhi::Device& device) {
    h = backends::vulkan::nativeHandles(device);
    VkDevice d = h.device;
    vkGetPhysicalDeviceMemoryProperties(h.physicalDevice, &memProps);
    beginRendering = reinterpret_cast<PFN_vkCmdBeginRendering>(vkGetDeviceProcAddr(d, "vkCmdBeginRendering"));
    endRendering = reinterpret_cast<PFN_vkCmdEndRendering>(vkGetDeviceProcAddr(d, "vkCmdEndRendering"));
    if (!beginRendering) {
      beginRendering = reinterpret_cast<PFN_vkCmdBeginRendering>(vkGetDeviceProcAddr(d, "vkCmdBeginRenderingKHR"));
      endRendering = reinterpret_cast<PFN_vkCmdEndRendering>(vkGetDeviceProcAddr(d, "vkCmdEndRenderingKHR"));
    }

    VkCommandPoolCreateInfo pci{};
    pci.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pci.queueFamilyIndex = h.queueFamily;
    vk(vkCreateCommandPool(d, &pci, nullptr, &pool), "vkCreateCommandPool");
    VkCommandBufferAllocateInfo ai{};
    ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    vk(vkAllocateCommandBuffers(d, &ai, &cmd), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fci{};
    fci.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    vk(vkCreateFence(d, &fci, nullptr, &fence), "vkCreateFence");

    // Target image, kept in COLOR_ATTACHMENT_OPTIMAL as the rhi's tracker keeps it between passes.
    VkImageCreateInfo ici{};
    ici.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
    ici.imageType = VK_IMAGE_TYPE_2D;
    ici.format = VK_FORMAT_R8G8B8A8_UNORM;
    ici.extent = {kSize, kSize, 1};
    ici.mipLevels = 1;
    ici.arrayLayers = 1;
    ici.samples = VK_SAMPLE_COUNT_1_BIT;
    ici.tiling = VK_IMAGE_TILING_OPTIMAL;
    ici.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    vk(vkCreateImage(d, &ici, nullptr, &image), "vkCreateImage");
    VkMemoryRequirements req{};
    vkGetImageMemoryRequirements(d, image, &req);
    VkMemoryAllocateInfo mai{};
    mai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = memoryType(req.memoryTypeBits);
    vk(vkAllocateMemory(d, &mai, nullptr, &imageMemory), "vkAllocateMemory");
    vk(vkBindImageMemory(d, image, imageMemory, 0), "vkBindImageMemory");
    VkImageViewCreateInfo vci{};
    vci.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
    vci.image = image;
    vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vci.format = ici.format;
    vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vk(vkCreateImageView(d, &vci, nullptr, &view), "vkCreateImageView");

    // Triangle pipeline.
    vs = module("tri.vert");
    fs = module("tri.frag");
    VkPipelineLayoutCreateInfo plci{};
    plci.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    vk(vkCreatePipelineLayout(d, &plci, nullptr, &triangleLayout), "vkCreatePipelineLayout");
    VkPipelineShaderStageCreateInfo stages[2]{};
    for (auto& s : stages) {
      s.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
      s.pName = "main";
    }
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vs;
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = fs;
    VkPipelineVertexInputStateCreateInfo vi{};
    vi.sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO;
    VkPipelineInputAssemblyStateCreateInfo ia{};
    ia.sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO;
    ia.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vp{};
    vp.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO;
    vp.viewportCount = 1;
    vp.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{};
    rs.sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO;
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo ms{};
    ms.sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO;
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{};
    ds.sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO;
    VkPipelineColorBlendAttachmentState blend{};
    blend.colorWriteMask = 0xF;
    VkPipelineColorBlendStateCreateInfo cb{};
    cb.sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO;
    cb.attachmentCount = 1;
    cb.pAttachments = &blend;
    const VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dy{};
    dy.sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO;
    dy.dynamicStateCount = 2;
    dy.pDynamicStates = dyn;
    const VkFormat colorFormat = VK_FORMAT_R8G8B8A8_UNORM;
    VkPipelineRenderingCreateInfo ri{};
    ri.sType = VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO;
    ri.colorAttachmentCount = 1;
    ri.pColorAttachmentFormats = &colorFormat;
    VkGraphicsPipelineCreateInfo gci{};
    gci.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO;
    gci.pNext = &ri;
    gci.stageCount = 2;
    gci.pStages = stages;
    gci.pVertexInputState = &vi;
    gci.pInputAssemblyState = &ia;
    gci.pViewportState = &vp;
    gci.pRasterizationState = &rs;
    gci.pMultisampleState = &ms;
    gci.pDepthStencilState = &ds;
    gci.pColorBlendState = &cb;
    gci.pDynamicState = &dy;
    gci.layout = triangleLayout;
    vk(vkCreateGraphicsPipelines(d, VK_NULL_HANDLE, 1, &gci, nullptr, &triangle), "vkCreateGraphicsPipelines");

    // Compute: counters buffer, one descriptor set, push constant.
    VkBufferCreateInfo bci{};
    bci.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    bci.size = kCounters * 4;
    bci.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    vk(vkCreateBuffer(d, &bci, nullptr, &buffer), "vkCreateBuffer");
    vkGetBufferMemoryRequirements(d, buffer, &req);
    mai.allocationSize = req.size;
    mai.memoryTypeIndex = memoryType(req.memoryTypeBits);
    vk(vkAllocateMemory(d, &mai, nullptr, &bufferMemory), "vkAllocateMemory");
    vk(vkBindBufferMemory(d, buffer, bufferMemory, 0), "vkBindBufferMemory");
    VkDescriptorSetLayoutBinding lb{};
    lb.binding = 0;
    lb.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    lb.descriptorCount = 1;
    lb.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
    VkDescriptorSetLayoutCreateInfo dslci{};
    dslci.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
    dslci.bindingCount = 1;
    dslci.pBindings = &lb;
    vk(vkCreateDescriptorSetLayout(d, &dslci, nullptr, &setLayout), "vkCreateDescriptorSetLayout");
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1};
    VkDescriptorPoolCreateInfo dpci{};
    dpci.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
    dpci.maxSets = 1;
    dpci.poolSizeCount = 1;
    dpci.pPoolSizes = &size;
    vk(vkCreateDescriptorPool(d, &dpci, nullptr, &descriptorPool), "vkCreateDescriptorPool");
    VkDescriptorSetAllocateInfo dsai{};
    dsai.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    dsai.descriptorPool = descriptorPool;
    dsai.descriptorSetCount = 1;
    dsai.pSetLayouts = &setLayout;
    vk(vkAllocateDescriptorSets(d, &dsai, &set), "vkAllocateDescriptorSets");
    VkDescriptorBufferInfo dbi{buffer, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet w{};
    w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w.dstSet = set;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w.pBufferInfo = &dbi;
    vkUpdateDescriptorSets(d, 1, &w, 0, nullptr);
    VkPushConstantRange pcr{VK_SHADER_STAGE_COMPUTE_BIT, 0, 4};
    plci.setLayoutCount = 1;
    plci.pSetLayouts = &setLayout;
    plci.pushConstantRangeCount = 1;
    plci.pPushConstantRanges = &pcr;
    vk(vkCreatePipelineLayout(d, &plci, nullptr, &touchLayout), "vkCreatePipelineLayout");
    cs = module("touch.comp");
    VkComputePipelineCreateInfo cci{};
    cci.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
    cci.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    cci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    cci.stage.module = cs;
    cci.stage.pName = "main";
    cci.layout = touchLayout;
    vk(vkCreateComputePipelines(d, VK_NULL_HANDLE, 1, &cci, nullptr, &touch), "vkCreateComputePipelines");

    // One-time: image to its attachment layout, counters zeroed.
    begin();
    VkImageMemoryBarrier ib{};
    ib.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
    ib.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
    ib.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    ib.newLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    ib.srcQueueFamilyIndex = ib.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    ib.image = image;
    ib.subresourceRange = vci.subresourceRange;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr,
                         0, nullptr, 1, &ib);
    vkCmdFillBuffer(cmd, buffer, 0, VK_WHOLE_SIZE, 0);
    bufferBarrier(VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    submitAndWait();
  }

  ~RawSide() {
    VkDevice d = h.device;
    vkDeviceWaitIdle(d);
    vkDestroyPipeline(d, touch, nullptr);
    vkDestroyPipelineLayout(d, touchLayout, nullptr);
    vkDestroyDescriptorPool(d, descriptorPool, nullptr);
    vkDestroyDescriptorSetLayout(d, setLayout, nullptr);
    vkDestroyBuffer(d, buffer, nullptr);
    vkFreeMemory(d, bufferMemory, nullptr);
    vkDestroyPipeline(d, triangle, nullptr);
    vkDestroyPipelineLayout(d, triangleLayout, nullptr);
    vkDestroyShaderModule(d, vs, nullptr);
    vkDestroyShaderModule(d, fs, nullptr);
    vkDestroyShaderModule(d, cs, nullptr);
    vkDestroyImageView(d, view, nullptr);
    vkDestroyImage(d, image, nullptr);
    vkFreeMemory(d, imageMemory, nullptr);
    vkDestroyFence(d, fence, nullptr);
    vkDestroyCommandPool(d, pool, nullptr);
  }

  void begin() {
    vkResetCommandPool(h.device, pool, 0);
    VkCommandBufferBeginInfo bi{};
    bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vkBeginCommandBuffer(cmd, &bi);
  }

  // The barriers the rhi places: per resource (the counters buffer; the target image, whose
  // layout stays COLOR_ATTACHMENT_OPTIMAL).
  void bufferBarrier(VkPipelineStageFlags src, VkAccessFlags srcAccess, VkPipelineStageFlags dst,
                     VkAccessFlags dstAccess) {
    VkBufferMemoryBarrier bb{};
    bb.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER;
    bb.srcAccessMask = srcAccess;
    bb.dstAccessMask = dstAccess;
    bb.srcQueueFamilyIndex = bb.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    bb.buffer = buffer;
    bb.size = VK_WHOLE_SIZE;
    vkCmdPipelineBarrier(cmd, src, dst, 0, 0, nullptr, 1, &bb, 0, nullptr);
  }
  void imageBarrier(VkPipelineStageFlags src, VkAccessFlags srcAccess, VkPipelineStageFlags dst,
                    VkAccessFlags dstAccess) {
    VkImageMemoryBarrier ib{};
    ib.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
    ib.srcAccessMask = srcAccess;
    ib.dstAccessMask = dstAccess;
    ib.oldLayout = ib.newLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    ib.srcQueueFamilyIndex = ib.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    ib.image = image;
    ib.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, src, dst, 0, 0, nullptr, 0, nullptr, 1, &ib);
  }

  void submitAndWait() {
    vkEndCommandBuffer(cmd);
    VkSubmitInfo si{};
    si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    vk(vkQueueSubmit(h.queue, 1, &si, fence), "vkQueueSubmit");
    vk(vkWaitForFences(h.device, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    vkResetFences(h.device, 1, &fence);
  }

  void recordDraws(int64_t n) {
    begin();
    // The rhi orders this pass's attachment writes after the previous iteration's (write after
    // write across submissions); the same barrier here.
    imageBarrier(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    VkRenderingAttachmentInfo color{};
    color.sType = VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO;
    color.imageView = view;
    color.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    VkRenderingInfo ri{};
    ri.sType = VK_STRUCTURE_TYPE_RENDERING_INFO;
    ri.renderArea = {{0, 0}, {kSize, kSize}};
    ri.layerCount = 1;
    ri.colorAttachmentCount = 1;
    ri.pColorAttachments = &color;
    beginRendering(cmd, &ri);
    const VkViewport vp{0, 0, float(kSize), float(kSize), 0, 1};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    const VkRect2D sc{{0, 0}, {kSize, kSize}};
    vkCmdSetScissor(cmd, 0, 1, &sc);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, triangle);
    for (int64_t i = 0; i < n; ++i) vkCmdDraw(cmd, 3, 1, 0, 0);
    endRendering(cmd);
  }

  // One dispatch per counter, read back through a mapping of the buffer's memory (host-visible
  // on lavapipe; a device-local-only type would need a staging copy, and is refused).
  std::vector<uint32_t> countersAfterOneRound() {
    const uint32_t type = memoryType(~0u);
    if (!(memProps.memoryTypes[type].propertyFlags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT))
      throw std::runtime_error("raw side: the counters' memory is not host-visible; cannot check them");
    auto read = [&] {
      std::vector<uint32_t> v(kCounters);
      void* p = nullptr;
      vk(vkMapMemory(h.device, bufferMemory, 0, kCounters * 4, 0, &p), "vkMapMemory");
      VkMappedMemoryRange range{.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, .memory = bufferMemory, .size = VK_WHOLE_SIZE};
      vkInvalidateMappedMemoryRanges(h.device, 1, &range);
      std::memcpy(v.data(), p, kCounters * 4);
      vkUnmapMemory(h.device, bufferMemory);
      return v;
    };
    const std::vector<uint32_t> before = read();
    recordDispatches(kCounters);
    bufferBarrier(VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                  VK_ACCESS_HOST_READ_BIT);
    submitAndWait();
    std::vector<uint32_t> after = read();
    for (uint32_t i = 0; i < kCounters; ++i) after[i] -= before[i];
    return after;
  }

  void recordDispatches(int64_t n) {
    begin();
    // Previous iteration's writes -> this one's reads and writes.
    bufferBarrier(VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, touch);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, touchLayout, 0, 1, &set, 0, nullptr);
    for (int64_t i = 0; i < n; ++i) {
      const uint32_t index = uint32_t(i) % kCounters;
      // Fairness: every dispatch reads and writes the same buffer, so the rhi's hazard tracker
      // puts a compute->compute barrier between each pair; the raw path places the same one.
      if (i > 0)
        bufferBarrier(VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
      vkCmdPushConstants(cmd, touchLayout, VK_SHADER_STAGE_COMPUTE_BIT, 0, 4, &index);
      vkCmdDispatch(cmd, 1, 1, 1);
    }
  }
};

struct Sides {
  RhiSide rhi{"vulkan"};
  RawSide raw{*rhi.device};
  Sides() { checkSameCounters(rhi.countersAfterOneRound(), raw.countersAfterOneRound()); }
};
Sides* g = nullptr;

void setItems(benchmark::State& state) { state.SetItemsProcessed(state.iterations() * state.range(0)); }

// (a) draws + submit + wait.
void Draws_Rhi(benchmark::State& state) {
  for (auto _ : state) {
    auto& d = *g->rhi.device;
    d.wait(d.submit(g->rhi.recordDraws(state.range(0))));
  }
  setItems(state);
}
// The same with the rhi's per-pass timestamps on (what `squall bench` uses): their cost is the
// driver's, shown beside the overhead rather than hidden in it.
void Draws_RhiTimestamps(benchmark::State& state) {
  for (auto _ : state) {
    auto& d = *g->rhi.device;
    d.wait(d.submit(g->rhi.recordDraws(state.range(0), true)));
  }
  setItems(state);
}
void Draws_Raw(benchmark::State& state) {
  for (auto _ : state) {
    g->raw.recordDraws(state.range(0));
    g->raw.submitAndWait();
  }
  setItems(state);
}

// (b) dependent dispatches + submit + wait.
void Dispatches_Rhi(benchmark::State& state) {
  for (auto _ : state) {
    auto& d = *g->rhi.device;
    d.wait(d.submit(g->rhi.recordDispatches(state.range(0))));
  }
  setItems(state);
}
void Dispatches_Raw(benchmark::State& state) {
  for (auto _ : state) {
    g->raw.recordDispatches(state.range(0));
    g->raw.submitAndWait();
  }
  setItems(state);
}

// (c) recording only. The rhi's CommandList records (and validates) the work; its translation
// to vkCmd* happens at submit, so it is part of (a), not of this.
void RecordDraws_Rhi(benchmark::State& state) {
  for (auto _ : state) {
    rhi::CommandList cmd = g->rhi.recordDraws(state.range(0));
    benchmark::DoNotOptimize(cmd.commandCount());
  }
  setItems(state);
}
void RecordDraws_Raw(benchmark::State& state) {
  for (auto _ : state) {
    g->raw.recordDraws(state.range(0));
    vkEndCommandBuffer(g->raw.cmd);
  }
  setItems(state);
}

// Wall-clock time: the submit+wait variants spend most of it waiting for the device (lavapipe
// executes on its own threads), which CPU time of this thread would not count.
#define SQUALL_BENCH(fn) \
  BENCHMARK(fn)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond)->UseRealTime()
SQUALL_BENCH(Draws_Rhi);
SQUALL_BENCH(Draws_Raw);
SQUALL_BENCH(Draws_RhiTimestamps);
SQUALL_BENCH(Dispatches_Rhi);
SQUALL_BENCH(Dispatches_Raw);
SQUALL_BENCH(RecordDraws_Rhi);
SQUALL_BENCH(RecordDraws_Raw);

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
    std::fprintf(stderr, "squall_bench_rhi_overhead: %s\n", e.what());
    return 1;
  }
  benchmark::Shutdown();
  return 0;
}
