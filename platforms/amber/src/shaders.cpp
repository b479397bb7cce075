#include "shaders.h"

#include <squall/rhi/types.h>

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>
#include <spirv-tools/libspirv.h>

#include <charconv>
#include <memory>
#include <mutex>
#include <sstream>

namespace squall::amber {
namespace {

struct Env {
  spv_target_env spirvTools = SPV_ENV_UNIVERSAL_1_0;
  glslang::EShTargetClientVersion client = glslang::EShTargetVulkan_1_0;
  glslang::EShTargetLanguageVersion spirv = glslang::EShTargetSpv_1_0;
};

// TARGET_ENV names as amber takes them (spv1.X, vulkan1.X); without one amber targets SPIR-V 1.0
// for Vulkan 1.0.
bool envOf(const std::string& name, Env& e) {
  static const struct {
    const char* name;
    Env env;
  } kEnvs[] = {
      {"spv1.0", {SPV_ENV_UNIVERSAL_1_0, glslang::EShTargetVulkan_1_0, glslang::EShTargetSpv_1_0}},
      {"spv1.1", {SPV_ENV_UNIVERSAL_1_1, glslang::EShTargetVulkan_1_1, glslang::EShTargetSpv_1_1}},
      {"spv1.2", {SPV_ENV_UNIVERSAL_1_2, glslang::EShTargetVulkan_1_1, glslang::EShTargetSpv_1_2}},
      {"spv1.3", {SPV_ENV_UNIVERSAL_1_3, glslang::EShTargetVulkan_1_1, glslang::EShTargetSpv_1_3}},
      {"spv1.4", {SPV_ENV_UNIVERSAL_1_4, glslang::EShTargetVulkan_1_2, glslang::EShTargetSpv_1_4}},
      {"spv1.5", {SPV_ENV_UNIVERSAL_1_5, glslang::EShTargetVulkan_1_2, glslang::EShTargetSpv_1_5}},
      {"vulkan1.0", {SPV_ENV_VULKAN_1_0, glslang::EShTargetVulkan_1_0, glslang::EShTargetSpv_1_0}},
      {"vulkan1.1", {SPV_ENV_VULKAN_1_1, glslang::EShTargetVulkan_1_1, glslang::EShTargetSpv_1_3}},
      {"vulkan1.2", {SPV_ENV_VULKAN_1_2, glslang::EShTargetVulkan_1_2, glslang::EShTargetSpv_1_5}},
  };
  if (name.empty()) return true;
  for (const auto& k : kEnvs)
    if (name == k.name) {
      e = k.env;
      return true;
    }
  return false;
}

EShLanguage languageOf(ShaderStage s) {
  switch (s) {
    case ShaderStage::Vertex: return EShLangVertex;
    case ShaderStage::Fragment: return EShLangFragment;
    case ShaderStage::Compute: return EShLangCompute;
  }
  return EShLangVertex;
}

// glslang's log names lines as "ERROR: 0:LINE: message"; each becomes "file:line: message" with
// LINE moved to the script's numbering.
std::string relocate(const std::string& log, const ShaderSource& s) {
  std::istringstream in(log);
  std::string line, out, first;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    int scriptLine = s.headerLine;
    std::string msg = line;
    const auto p = line.find(" 0:");
    if (p != std::string::npos) {
      const char* b = line.data() + p + 3;
      const char* e = line.data() + line.size();
      int n = 0;
      auto [ptr, ec] = std::from_chars(b, e, n);
      if (ec == std::errc() && ptr < e && *ptr == ':' && n > 0) {
        scriptLine = s.firstLine + n - 1;
        msg = line.substr(0, p) + std::string(ptr + 1, e);
      }
    }
    if (msg.find("compilation terminated") != std::string::npos) continue;
    out += (out.empty() ? "" : "\n") + s.file + ":" + std::to_string(scriptLine) + ": " + msg;
  }
  return out;
}

std::vector<uint32_t> compile(const ShaderSource& s, const Env& env) {
  static std::once_flag once;
  std::call_once(once, [] { glslang::InitializeProcess(); });
  const EShLanguage lang = languageOf(s.stage);
  glslang::TShader shader(lang);
  const char* text = s.text.c_str();
  const int length = static_cast<int>(s.text.size());
  shader.setStringsWithLengths(&text, &length, 1);
  shader.setEnvInput(glslang::EShSourceGlsl, lang, glslang::EShClientVulkan, 100);
  shader.setEnvClient(glslang::EShClientVulkan, env.client);
  shader.setEnvTarget(glslang::EShTargetSpv, env.spirv);
  const auto messages = static_cast<EShMessages>(EShMsgSpvRules | EShMsgVulkanRules);
  const std::string what = s.file + ":" + std::to_string(s.headerLine) + ": SHADER '" + s.name + "' (GLSL) does not compile";
  if (!shader.parse(GetDefaultResources(), 100, false, messages))
    throw Error(what + ":\n" + relocate(shader.getInfoLog(), s));
  glslang::TProgram program;
  program.addShader(&shader);
  if (!program.link(messages)) throw Error(what + " (link):\n" + relocate(program.getInfoLog(), s));
  std::vector<unsigned> words;
  glslang::SpvOptions options;
  options.validate = false;  // the rhi validates every module (spirv-val) in createShader
  glslang::GlslangToSpv(*program.getIntermediate(lang), words, &options);
  return {words.begin(), words.end()};
}

}  // namespace

bool knownTargetEnv(const std::string& env) {
  Env e;
  return envOf(env, e);
}

std::vector<uint32_t> compileGlsl(const ShaderSource& s) {
  Env env;
  envOf(s.targetEnv, env);
  return compile(s, env);
}

std::vector<uint32_t> assembleSpirv(const ShaderSource& s) {
  Env env;
  envOf(s.targetEnv, env);
  spv_context ctx = spvContextCreate(env.spirvTools);
  spv_binary binary = nullptr;
  spv_diagnostic diag = nullptr;
  const spv_result_t r = spvTextToBinary(ctx, s.text.data(), s.text.size(), &binary, &diag);
  std::vector<uint32_t> words;
  std::string error;
  if (r != SPV_SUCCESS) {
    int line = s.headerLine;
    std::string msg = "spvTextToBinary failed";
    if (diag) {
      line = s.firstLine + static_cast<int>(diag->position.line);
      msg = diag->error ? diag->error : msg;
    }
    error = s.file + ":" + std::to_string(line) + ": SHADER '" + s.name + "' (SPIRV-ASM) does not assemble: " + msg;
  } else {
    words.assign(binary->code, binary->code + binary->wordCount);
  }
  spvBinaryDestroy(binary);
  spvDiagnosticDestroy(diag);
  spvContextDestroy(ctx);
  if (!error.empty()) throw Error(error);
  return words;
}

std::vector<uint32_t> passthroughVertexShader(const std::string& file, int line) {
  ShaderSource s;
  s.file = file;
  s.firstLine = s.headerLine = line;
  s.name = "PASSTHROUGH";
  s.stage = ShaderStage::Vertex;
  s.text = "#version 430\nlayout(location = 0) in vec4 position;\nvoid main() { gl_Position = position; }\n";
  return compileGlsl(s);
}

}  // namespace squall::amber
