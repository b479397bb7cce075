// Shaders and programs: the same SPIR-V as every backend, translated to GLSL by SPIRV-Cross.
//
// Why at run time (createShader / pipeline creation) and not at build time: a user's SPIR-V
// arrives at run time and needs the translation anyway, and the GL binding points depend on the
// pipeline (below), so one path serves squall's shaders and users' alike.
//
// Binding remap. Vulkan names a resource by (set, binding); GL has one flat namespace of binding
// points per resource class. Per pipeline, from the merged bindings the rhi hands over (sorted by
// (set, binding)), each class is numbered densely in that order:
//   uniform blocks   -> UBO bindings 1, 2, ...   (0 is reserved for the push constant block)
//   storage blocks   -> SSBO bindings 0, 1, ...
//   sampled textures -> texture units 0, 1, ...
//   storage images   -> image units 0, 1, ...
// The numbers are set as Binding decorations on the SPIRV-Cross compiler before compile (4.5:
// layout(binding = N) in the GLSL). GLSL 3.30 has no binding qualifier, so the resources are
// also renamed (sq_ubo_N, sq_tex_N, sq_push, ...) and bound by name after linking, which both
// entries do. Push constants become a uniform block (emit_push_constant_as_uniform_buffer) at
// binding 0; the encoder streams their bytes into it. Stage interface variables are renamed by
// location (sq_io_N) so that GLSL 3.30's by-name matching links what Vulkan links by location.
#include <squall/rhi/types.h>

#include <spirv_cross/spirv_glsl.hpp>

#include <algorithm>

#include "gl_internal.h"

namespace squall::backends::opengl {

namespace {

using rhi::BindingType;

const char* stageWord(rhi::ShaderStage s) {
  switch (s) {
    case rhi::kStageVertex: return "vertex";
    case rhi::kStageGeometry: return "geometry";
    case rhi::kStageFragment: return "fragment";
    case rhi::kStageCompute: return "compute";
  }
  return "?";
}

GLenum glStage(rhi::ShaderStage s) {
  switch (s) {
    case rhi::kStageVertex: return GL_VERTEX_SHADER;
    case rhi::kStageGeometry: return GL_GEOMETRY_SHADER;
    case rhi::kStageFragment: return GL_FRAGMENT_SHADER;
    case rhi::kStageCompute: return GL_COMPUTE_SHADER;
  }
  return GL_VERTEX_SHADER;
}

std::string slotName(BindingType t, GLuint index) {
  switch (t) {
    case BindingType::UniformBuffer: return "sq_ubo_" + std::to_string(index);
    case BindingType::StorageBuffer: return "sq_ssbo_" + std::to_string(index);
    case BindingType::SampledTexture: return "sq_tex_" + std::to_string(index);
    case BindingType::StorageTexture: return "sq_img_" + std::to_string(index);
  }
  return "sq_unknown";
}

std::vector<GLSlot> assignSlots(std::span<const rhi::BindingInfo> bindings) {
  std::vector<GLSlot> slots;
  GLuint next[4] = {1, 0, 0, 0};  // per BindingType; UBO 0 is the push constant block
  for (const auto& b : bindings) slots.push_back({b.set, b.binding, b.type, next[size_t(b.type)]++});
  return slots;
}

// SPIR-V -> GLSL with the given slots. lastPreRaster: the stage that feeds the rasterizer.
// prevStage: the stage before this one in its pipeline (names this stage's inputs).
std::string translate(const GLShader& sh, const std::vector<GLSlot>& slots, bool gl45, bool lastPreRaster,
                      rhi::ShaderStage prevStage) {
  const std::string& name = sh.reflection.name;
  try {
    spirv_cross::CompilerGLSL comp(sh.words);
    const spirv_cross::ShaderResources res = comp.get_shader_resources();
    auto remap = [&](const spirv_cross::Resource& r, BindingType type, bool renameType) {
      const uint32_t set = comp.get_decoration(r.id, spv::DecorationDescriptorSet);
      const uint32_t binding = comp.get_decoration(r.id, spv::DecorationBinding);
      auto it = std::find_if(slots.begin(), slots.end(),
                             [&](const GLSlot& s) { return s.set == set && s.binding == binding; });
      if (it == slots.end() || it->type != type)
        throw Error("shader '" + name + "': (set " + std::to_string(set) + ", binding " + std::to_string(binding) +
                    ") is not in the pipeline's bindings as a " + rhi::toString(type));
      comp.unset_decoration(r.id, spv::DecorationDescriptorSet);
      comp.set_decoration(r.id, spv::DecorationBinding, it->index);
      comp.set_name(renameType ? spirv_cross::ID(r.base_type_id) : r.id, slotName(type, it->index));
    };
    for (const auto& r : res.uniform_buffers) remap(r, BindingType::UniformBuffer, true);
    for (const auto& r : res.storage_buffers) remap(r, BindingType::StorageBuffer, true);
    for (const auto& r : res.sampled_images) remap(r, BindingType::SampledTexture, false);
    for (const auto& r : res.storage_images) remap(r, BindingType::StorageTexture, false);
    for (const auto& r : res.push_constant_buffers) {
      comp.set_decoration(r.id, spv::DecorationBinding, kPushConstantBinding);
      comp.set_name(r.base_type_id, "sq_push");
    }
    const rhi::ShaderStage stage = sh.reflection.stage;
    // A stage's outputs are named after the stage, its inputs after the stage before it.
    auto ioName = [&](rhi::ShaderStage producer, uint32_t id) {
      return std::string("sq_") + stageWord(producer) + "_" +
             std::to_string(comp.get_decoration(id, spv::DecorationLocation));
    };
    if (stage != rhi::kStageVertex && stage != rhi::kStageCompute)
      for (const auto& r : res.stage_inputs) comp.set_name(r.id, ioName(prevStage, r.id));
    if (stage != rhi::kStageFragment && stage != rhi::kStageCompute)
      for (const auto& r : res.stage_outputs) comp.set_name(r.id, ioName(stage, r.id));

    spirv_cross::CompilerGLSL::Options opt = comp.get_common_options();
    opt.version = gl45 ? 450 : 330;
    opt.es = false;
    opt.vulkan_semantics = false;
    opt.enable_420pack_extension = false;  // a 3.3 platform need not have it; bound by name
    opt.emit_push_constant_as_uniform_buffer = true;
    opt.vertex.support_nonzero_base_instance = true;  // gl_InstanceIndex = gl_InstanceID + a uniform
    opt.vertex.flip_vert_y = false;  // origin: see gl_internal.h
    // 3.3 has no glClipControl: map Vulkan's z in [0, w] to GL's [-w, w] in the last stage.
    opt.vertex.fixup_clipspace = !gl45 && lastPreRaster;
    comp.set_common_options(opt);
    std::string glsl = comp.compile();
    if (!gl45) {
      // SPIRV-Cross uses ARB_shader_draw_parameters where the driver has it; the 3.3 stand-in
      // keeps to 3.3 core and sets SPIRV_Cross_BaseInstance itself.
      const std::string ifdef = "#ifdef GL_ARB_shader_draw_parameters";
      for (size_t p = 0; (p = glsl.find(ifdef, p)) != std::string::npos;)
        glsl.replace(p, ifdef.size(), "#if 0 // GL 3.3 core: no ARB_shader_draw_parameters");
    }
    if (opt.vertex.fixup_clipspace && stage == rhi::kStageGeometry) {
      // SPIRV-Cross applies the fixup at the end of vertex shaders only; a geometry shader
      // needs it before every EmitVertex().
      const std::string fix = "gl_Position.z = 2.0 * gl_Position.z - gl_Position.w;\n    EmitVertex();";
      for (size_t p = 0; (p = glsl.find("EmitVertex();", p)) != std::string::npos; p += fix.size())
        glsl.replace(p, std::string("EmitVertex();").size(), fix);
    }
    return glsl;
  } catch (const spirv_cross::CompilerError& e) {
    throw Error("shader '" + name + "': SPIRV-Cross cannot translate it to GLSL " + (gl45 ? "4.50" : "3.30") + ": " +
                e.what());
  }
}

struct StageSource {
  const GLShader* shader;
  std::string glsl;
};

GLuint buildProgram(Context& ctx, const std::string& pipeline, const std::vector<StageSource>& stages) {
  const GL& gl = ctx.gl;
  const size_t mark = ctx.messages.size();
  auto failWith = [&](const std::string& why) -> void {
    // The driver's log is in the Error; its debug-output copy of the same failure is dropped.
    ctx.messages.resize(mark);
    ctx.clearErrors();
    throw Error(why);
  };
  GLuint program = gl.CreateProgram();
  std::vector<GLuint> shaders;
  auto cleanup = [&] {
    for (GLuint s : shaders) gl.DeleteShader(s);
  };
  for (const auto& st : stages) {
    GLuint s = gl.CreateShader(glStage(st.shader->reflection.stage));
    shaders.push_back(s);
    const char* src = st.glsl.c_str();
    gl.ShaderSource(s, 1, &src, nullptr);
    gl.CompileShader(s);
    GLint ok = GL_FALSE;
    gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      GLint len = 0;
      gl.GetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
      std::string log(size_t(std::max(len, 1)), '\0');
      gl.GetShaderInfoLog(s, len, nullptr, log.data());
      cleanup();
      gl.DeleteProgram(program);
      failWith("pipeline '" + pipeline + "': the GL driver rejected the " + stageWord(st.shader->reflection.stage) +
               " stage (shader '" + st.shader->reflection.name + "', GLSL from SPIRV-Cross): " + log.c_str());
    }
    gl.AttachShader(program, s);
  }
  gl.LinkProgram(program);
  GLint ok = GL_FALSE;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  for (GLuint s : shaders) gl.DetachShader(program, s);
  cleanup();
  if (!ok) {
    GLint len = 0;
    gl.GetProgramiv(program, GL_INFO_LOG_LENGTH, &len);
    std::string log(size_t(std::max(len, 1)), '\0');
    gl.GetProgramInfoLog(program, len, nullptr, log.data());
    gl.DeleteProgram(program);
    failWith("pipeline '" + pipeline + "': the GL driver cannot link its stages: " + log.c_str());
  }
  return program;
}

void checkSlotLimits(Context& ctx, const std::string& pipeline, const std::vector<GLSlot>& slots) {
  uint32_t count[4] = {1, 0, 0, 0};
  for (const auto& s : slots) count[size_t(s.type)]++;
  auto limit = [&](GLenum e) {
    GLint v = 0;
    ctx.gl.GetIntegerv(e, &v);
    return uint32_t(std::max(v, 0));
  };
  const GLenum limits[4] = {GL_MAX_UNIFORM_BUFFER_BINDINGS, GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS,
                            GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS, GL_MAX_IMAGE_UNITS};
  for (size_t t = 0; t < 4; ++t) {
    const bool need = t == 0 ? count[t] > 1 : count[t] > 0;
    if (!need) continue;
    if (!ctx.gl45 && t != 0 && t != 2)
      throw Error("pipeline '" + pipeline + "' uses " + rhi::toString(BindingType(t)) +
                  " bindings, which OpenGL 3.3 core does not have");
    const uint32_t max = limit(limits[t]);
    if (count[t] > max)
      throw Error("pipeline '" + pipeline + "' needs " + std::to_string(count[t]) + " GL bindings for " +
                  rhi::toString(BindingType(t)) + " resources; the context has " + std::to_string(max));
  }
}

std::unique_ptr<GLPipeline> finishPipeline(const std::shared_ptr<Context>& ctx, const std::string& name,
                                           std::vector<GLSlot> slots, GLuint program, uint32_t pushConstantSize) {
  const GL& gl = ctx->gl;
  auto p = std::make_unique<GLPipeline>();
  p->ctx = ctx;
  p->program = program;
  p->name = name;
  p->pushConstantSize = pushConstantSize;
  gl.UseProgram(program);
  for (const auto& s : slots) {
    const std::string n = slotName(s.type, s.index);
    if (s.type == BindingType::UniformBuffer) {
      const GLuint idx = gl.GetUniformBlockIndex(program, n.c_str());
      if (idx != GL_INVALID_INDEX) gl.UniformBlockBinding(program, idx, s.index);
    } else if (s.type == BindingType::SampledTexture) {
      const GLint loc = gl.GetUniformLocation(program, n.c_str());
      if (loc >= 0) gl.Uniform1i(loc, GLint(s.index));
    }
  }
  const GLuint pushIdx = gl.GetUniformBlockIndex(program, "sq_push");
  if (pushIdx != GL_INVALID_INDEX) {
    gl.UniformBlockBinding(program, pushIdx, kPushConstantBinding);
    GLint size = 0;
    gl.GetActiveUniformBlockiv(program, pushIdx, GL_UNIFORM_BLOCK_DATA_SIZE, &size);
    p->pushBlockSize = uint32_t(std::max(size, 0));
  }
  p->baseInstanceLocation = gl.GetUniformLocation(program, "SPIRV_Cross_BaseInstance");
  gl.UseProgram(0);
  p->slots = std::move(slots);
  if (ctx->debugNames) ctx->label(GL_PROGRAM, program, name);
  ctx->checkErrors("creating pipeline '" + name + "'");
  return p;
}

}  // namespace

GLPipeline::~GLPipeline() {
  ctx->current();
  ctx->gl.DeleteProgram(program);
}

std::unique_ptr<rb::ShaderObject> createShader(const std::shared_ptr<Context>& ctx, std::span<const uint32_t> words,
                                               const rhi::ShaderReflection& reflection) {
  auto s = std::make_unique<GLShader>();
  s->words.assign(words.begin(), words.end());
  s->reflection = reflection;
  if (!ctx->gl45 && reflection.stage == rhi::kStageCompute)
    throw Error("shader '" + reflection.name + "' is a compute shader; OpenGL 3.3 core has no compute stage");
  // Translated now with the module's own bindings, so that SPIR-V outside what SPIRV-Cross or
  // GLSL can express is an error naming the shader at load time; pipelines translate again
  // with their merged bindings.
  s->glsl = translate(*s, assignSlots(reflection.bindings), ctx->gl45,
                      reflection.stage == rhi::kStageVertex || reflection.stage == rhi::kStageGeometry,
                      reflection.stage == rhi::kStageGeometry ? rhi::kStageVertex : rhi::kStageGeometry);
  return s;
}

std::unique_ptr<rb::PipelineObject> createGraphicsPipeline(const std::shared_ptr<Context>& ctx,
                                                           const rhi::GraphicsPipelineDesc& desc, GLShader* vs,
                                                           GLShader* gs, GLShader* fs,
                                                           std::span<const rhi::BindingInfo> bindings,
                                                           uint32_t pushConstantSize) {
  ctx->current();
  std::vector<GLSlot> slots = assignSlots(bindings);
  checkSlotLimits(*ctx, desc.name, slots);
  if (!ctx->gl45) {
    // 3.3 has one blend function and equation for all targets (glBlendFuncSeparatei is 4.0).
    const rhi::BlendState* first = nullptr;
    for (const auto& t : desc.colorTargets) {
      if (!t.blend.enabled) continue;
      if (!first) first = &t.blend;
      const auto& b = t.blend;
      if (b.srcColor != first->srcColor || b.dstColor != first->dstColor || b.colorOp != first->colorOp ||
          b.srcAlpha != first->srcAlpha || b.dstAlpha != first->dstAlpha || b.alphaOp != first->alphaOp)
        throw Error("pipeline '" + desc.name +
                    "' blends its colour targets differently; OpenGL 3.3 has one blend function for all targets");
    }
  }
  std::vector<StageSource> stages;
  stages.push_back({vs, translate(*vs, slots, ctx->gl45, gs == nullptr, rhi::kStageVertex)});
  if (gs) stages.push_back({gs, translate(*gs, slots, ctx->gl45, true, rhi::kStageVertex)});
  if (fs) stages.push_back({fs, translate(*fs, slots, ctx->gl45, false, gs ? rhi::kStageGeometry : rhi::kStageVertex)});
  const GLuint program = buildProgram(*ctx, desc.name, stages);
  auto p = finishPipeline(ctx, desc.name, std::move(slots), program, pushConstantSize);
  p->desc = desc;
  p->mode = toGL(desc.topology);
  return p;
}

std::unique_ptr<rb::PipelineObject> createComputePipeline(const std::shared_ptr<Context>& ctx,
                                                          const rhi::ComputePipelineDesc& desc, GLShader* cs,
                                                          std::span<const rhi::BindingInfo> bindings,
                                                          uint32_t pushConstantSize) {
  ctx->current();
  if (!ctx->gl45) throw Error("pipeline '" + desc.name + "': OpenGL 3.3 core has no compute shaders");
  std::vector<GLSlot> slots = assignSlots(bindings);
  checkSlotLimits(*ctx, desc.name, slots);
  const GLuint program = buildProgram(*ctx, desc.name, {{cs, translate(*cs, slots, true, false, rhi::kStageCompute)}});
  auto p = finishPipeline(ctx, desc.name, std::move(slots), program, pushConstantSize);
  p->compute = true;
  return p;
}

}  // namespace squall::backends::opengl
