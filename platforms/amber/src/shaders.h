// A script's shader sources to SPIR-V: GLSL through glslang's library (as glslangValidator does
// at build time for squall's own shaders), SPIR-V assembly through SPIRV-Tools (spvTextToBinary).
// Errors throw squall::Error "file:line: ..." with the line in the script where the compiler
// points (the source starts at `firstLine`).
#pragma once

#include "script.h"

#include <string>
#include <vector>

namespace squall::amber {

struct ShaderSource {
  std::string file;
  int firstLine = 0;    // the script line of the source's first line
  int headerLine = 0;   // the SHADER line
  std::string name;
  ShaderStage stage = ShaderStage::Vertex;
  std::string targetEnv;  // TARGET_ENV as written ("spv1.0", "vulkan1.1"); empty: amber's default
  std::string text;
};

// True when `env` is a TARGET_ENV this runner knows.
bool knownTargetEnv(const std::string& env);

std::vector<uint32_t> compileGlsl(const ShaderSource& s);
std::vector<uint32_t> assembleSpirv(const ShaderSource& s);
// amber's PASSTHROUGH vertex shader: location 0 (a vec4) to gl_Position.
std::vector<uint32_t> passthroughVertexShader(const std::string& file, int line);

}  // namespace squall::amber
