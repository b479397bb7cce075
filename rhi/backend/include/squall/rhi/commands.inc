// squall rhi — the one list of commands, in the manner of Filament's DriverAPI.inc.
//
// Each command is declared here once and expanded where it is needed:
//   * the Encoder interface (driver.h) and every backend's override declarations
//     (encoder_overrides.inc, included inside a backend's encoder class);
//   * the recorded commands cmd::<Name> and the Command variant of them (rhi/src/device_impl.h);
//   * the walker that hands a recorded list to an encoder (rhi/src/device.cpp).
// CommandList's calls (device.h) validate and record them (command_list.cpp): a command missing
// here can be neither recorded, walked nor encoded.
//
//   SQUALL_COMMAND(Name, method, (Type, name)...)
//       Recorded as cmd::Name{Type name; ...} and handed as recorded to Encoder::method, each
//       handle resolved to the backend's object: a parameter's type at the Encoder is
//       backend::Arg<Type> (rhi::Buffer -> BufferObject*, rhi::Texture -> TextureObject*,
//       rhi::Pipeline -> PipelineObject*; scalars by value, other structs by const reference).
//   SQUALL_RECORDED(Name)
//       Recorded as cmd::Name, declared by hand in device_impl.h because it carries what only the
//       rhi resolves at submit (hoisted accesses and their barriers, binding tables, pass names
//       and timestamp slots); the walker turns it into the SQUALL_ENCODER_CALLs below.
//   SQUALL_ENCODER_CALL(method, (Type, name)...)
//       An Encoder method the walker calls for SQUALL_RECORDED commands.
// A macro left undefined expands to nothing, except SQUALL_COMMAND, which then expands to
// SQUALL_ENCODER_CALL(method, ...): defining SQUALL_ENCODER_CALL alone visits every Encoder
// method. All three are undefined at the end of this file.
//
// What every Encoder method may assume (the rhi validated it when recording and resolved it at
// submit): every object is alive and this backend's own; every offset, size, mip, layer and
// region lies inside its resource, and copy regions have their width and height resolved (never
// 0); draws come inside a render pass, with a graphics pipeline set whose whole layout was
// bound by setBindings; dispatches and copies come outside render passes, dispatches with a
// compute pipeline set; the barrier a command needs comes before it.

#ifndef SQUALL_ENCODER_CALL
#define SQUALL_ENCODER_CALL(method, ...)
#endif
#ifndef SQUALL_COMMAND
#define SQUALL_COMMAND(Name, method, ...) SQUALL_ENCODER_CALL(method __VA_OPT__(, ) __VA_ARGS__)
#endif
#ifndef SQUALL_RECORDED
#define SQUALL_RECORDED(Name)
#endif

// The accesses of the next command (outside render passes) or of a whole render pass (before
// it); the hazard tracker turns them into one global barrier.
SQUALL_RECORDED(Barrier)
SQUALL_ENCODER_CALL(barrier, (rhi::backend::Barrier, barrier))

// Render passes and timed passes (beginPass/endPass). Each pass i has timestamps 2i and 2i+1,
// written by begin/endTimedPass around it; with a timestamp count of 0 (Driver::begin) they
// only label the pass for debug tools.
SQUALL_RECORDED(BeginRenderPass)
SQUALL_RECORDED(EndRenderPass)
SQUALL_RECORDED(BeginPass)
SQUALL_RECORDED(EndPass)
SQUALL_ENCODER_CALL(beginTimedPass, (std::string_view, name), (uint32_t, timestampIndex))
SQUALL_ENCODER_CALL(endTimedPass, (uint32_t, timestampIndex))
SQUALL_ENCODER_CALL(beginRenderPass, (rhi::backend::ResolvedRenderPass, pass))
SQUALL_ENCODER_CALL(endRenderPass)

// State. Viewport and scissor default to the whole render pass at its begin.
SQUALL_COMMAND(SetPipeline, setPipeline, (rhi::Pipeline, pipeline))
SQUALL_COMMAND(SetViewport, setViewport, (rhi::Viewport, viewport))
SQUALL_COMMAND(SetScissor, setScissor, (rhi::Rect, rect))
SQUALL_COMMAND(SetVertexBuffer, setVertexBuffer, (uint32_t, slot), (rhi::Buffer, buffer), (uint64_t, offset))
SQUALL_COMMAND(SetIndexBuffer, setIndexBuffer, (rhi::Buffer, buffer), (rhi::IndexType, type), (uint64_t, offset))
// The full binding table of the current pipeline, sorted by (set, binding), before the draw or
// dispatch that first uses it.
SQUALL_RECORDED(SetBindings)
SQUALL_ENCODER_CALL(setBindings, (std::span<const rhi::backend::ResolvedBinding>, bindings))
// Bytes [offset, offset + data.size()) of the current pipeline's push constant block.
SQUALL_RECORDED(PushConstants)
SQUALL_ENCODER_CALL(pushConstants, (uint32_t, offset), (std::span<const std::byte>, data))

// Work.
SQUALL_COMMAND(Draw, draw, (uint32_t, vertexCount), (uint32_t, instanceCount), (uint32_t, firstVertex),
               (uint32_t, firstInstance))
SQUALL_COMMAND(DrawIndexed, drawIndexed, (uint32_t, indexCount), (uint32_t, instanceCount), (uint32_t, firstIndex),
               (int32_t, vertexOffset), (uint32_t, firstInstance))
SQUALL_COMMAND(DrawIndirect, drawIndirect, (rhi::Buffer, args), (uint64_t, offset), (uint32_t, drawCount),
               (uint32_t, stride))
SQUALL_COMMAND(DrawIndexedIndirect, drawIndexedIndirect, (rhi::Buffer, args), (uint64_t, offset),
               (uint32_t, drawCount), (uint32_t, stride))
SQUALL_COMMAND(Dispatch, dispatch, (uint32_t, x), (uint32_t, y), (uint32_t, z))
SQUALL_COMMAND(DispatchIndirect, dispatchIndirect, (rhi::Buffer, args), (uint64_t, offset))

// Transfers. A copyBuffer source recorded as no buffer is the list's transient data
// (updateBuffer); the encoder gets the transient upload buffer in its place.
SQUALL_COMMAND(CopyBuffer, copyBuffer, (rhi::Buffer, src), (uint64_t, srcOffset), (rhi::Buffer, dst),
               (uint64_t, dstOffset), (uint64_t, size))
SQUALL_COMMAND(CopyBufferToTexture, copyBufferToTexture, (rhi::Buffer, src), (rhi::Texture, dst),
               (rhi::BufferTextureCopy, region))
SQUALL_COMMAND(CopyTextureToBuffer, copyTextureToBuffer, (rhi::Texture, src), (rhi::Buffer, dst),
               (rhi::BufferTextureCopy, region))
SQUALL_COMMAND(CopyTexture, copyTexture, (rhi::Texture, src), (rhi::Texture, dst), (rhi::TextureCopy, region))
SQUALL_COMMAND(FillBuffer, fillBuffer, (rhi::Buffer, dst), (uint64_t, offset), (uint64_t, size), (uint32_t, value))

#undef SQUALL_COMMAND
#undef SQUALL_RECORDED
#undef SQUALL_ENCODER_CALL
