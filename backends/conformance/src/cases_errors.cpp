// Bad input: the rhi validates every call before a backend sees it, throws squall::Error naming
// the resource and the reason, and leaves nothing half-done — so no validation message follows
// (runCase fails the case on any).
#include "helpers.h"

namespace squall::conformance {

namespace {

// copyBuffer reading past the end of its source, then writing past the end of its destination.
Result errorCopyOutOfRange(Context& ctx) {
  rhi::Buffer src = ctx.buffer({.size = 64, .name = "conformance-copy-src"});
  rhi::Buffer dst = ctx.buffer({.size = 64, .name = "conformance-copy-dst"});
  ctx.expectError(
      [&] {
        rhi::CommandList cmd = ctx.device().commands("bad copy");
        cmd.copyBuffer(src, 32, dst, 0, 64);
        ctx.submitAndWait(std::move(cmd));
      },
      {"conformance-copy-src"}, "copyBuffer reading bytes [32, 96) of a 64-byte source");
  ctx.expectError(
      [&] {
        rhi::CommandList cmd = ctx.device().commands("bad copy");
        cmd.copyBuffer(src, 0, dst, 16, 64);
        ctx.submitAndWait(std::move(cmd));
      },
      {"conformance-copy-dst"}, "copyBuffer writing bytes [16, 80) of a 64-byte destination");
  return ctx.result();
}

// A render-target-only texture bound where the shader samples it.
Result errorTextureNotSampled(Context& ctx) {
  rhi::Texture rtOnly = renderTarget(ctx, Format::RGBA8Unorm, 4, 4, "conformance-rt-only");
  rhi::Texture target = renderTarget(ctx, Format::RGBA8Unorm, 4, 4, "conformance-target");
  rhi::Sampler s = ctx.sampler({.name = "conformance-sampler"});
  rhi::Pipeline p = fullscreenPipeline(ctx, "sample_fullscreen.frag", {{.format = Format::RGBA8Unorm}}, "sampling");
  ctx.expectError(
      [&] {
        rhi::CommandList cmd = ctx.device().commands("bad binding");
        cmd.beginRenderPass({.name = "bad binding", .colors = {{.texture = target}}});
        cmd.setPipeline(p);
        cmd.bindTexture("tex", rtOnly, s);
        cmd.pushConstants(std::array<float, 4>{0.25f, 0.25f, 0, 0});
        cmd.draw(3);
        cmd.endRenderPass();
        ctx.submitAndWait(std::move(cmd));
      },
      {"conformance-rt-only"}, "binding a texture without kTextureSampled for sampling");
  return ctx.result();
}

// A pipeline whose fragment shader reads location 1, which its vertex shader does not write.
Result errorInterfaceMismatch(Context& ctx) {
  rhi::Shader vs = ctx.shader("mismatch.vert");
  rhi::Shader fs = ctx.shader("mismatch.frag");
  ctx.expectError(
      [&] {
        ctx.pipeline(rhi::GraphicsPipelineDesc{.vertex = vs,
                                               .fragment = fs,
                                               .colorTargets = {{.format = Format::RGBA8Unorm}},
                                               .name = "conformance-mismatch"});
      },
      {"mismatch.frag"}, "a fragment input at location 1 that the vertex shader does not write");
  return ctx.result();
}

// A destroyed buffer used again: the stale handle is caught and reported with its name.
Result errorStaleHandle(Context& ctx) {
  rhi::Buffer stale = ctx.device().createBuffer({.size = 64, .name = "conformance-stale"});
  rhi::Buffer dst = ctx.buffer({.size = 64, .name = "conformance-stale-dst"});
  ctx.device().destroy(stale);
  ctx.expectError(
      [&] {
        rhi::CommandList cmd = ctx.device().commands("stale");
        cmd.copyBuffer(stale, 0, dst, 0, 64);
        ctx.submitAndWait(std::move(cmd));
      },
      {"conformance-stale"}, "copyBuffer from a destroyed buffer");
  return ctx.result();
}

// A draw whose pipeline declares a sampled texture that was never bound.
Result errorMissingBinding(Context& ctx) {
  rhi::Texture target = renderTarget(ctx, Format::RGBA8Unorm, 4, 4, "conformance-target");
  rhi::Pipeline p = fullscreenPipeline(ctx, "sample_fullscreen.frag", {{.format = Format::RGBA8Unorm}},
                                       "conformance-unbound");
  ctx.expectError(
      [&] {
        rhi::CommandList cmd = ctx.device().commands("missing binding");
        cmd.beginRenderPass({.name = "missing binding", .colors = {{.texture = target}}});
        cmd.setPipeline(p);
        cmd.pushConstants(std::array<float, 4>{0.25f, 0.25f, 0, 0});
        cmd.draw(3);
        cmd.endRenderPass();
        ctx.submitAndWait(std::move(cmd));
      },
      // The binding by its quoted name (a bare "tex" would match any message saying "texture"),
      // and the pipeline's.
      {"'tex'", "'conformance-unbound'"}, "a draw with the pipeline's texture 'tex' unbound");
  return ctx.result();
}

}  // namespace

void registerErrorCases(std::vector<Case>& out) {
  out.push_back({"error_copy_out_of_range", "out-of-range copyBuffer throws naming the buffer", errorCopyOutOfRange});
  out.push_back({"error_texture_not_sampled", "sampling a texture without kTextureSampled throws naming it",
                 errorTextureNotSampled});
  out.push_back({"error_interface_mismatch", "a fragment input the vertex shader does not write throws",
                 errorInterfaceMismatch});
  out.push_back({"error_stale_handle", "a destroyed buffer's handle is caught and named", errorStaleHandle});
  out.push_back({"error_missing_binding", "a draw with an unbound texture throws naming the binding",
                 errorMissingBinding});
}

}  // namespace squall::conformance
