// squall — shaders embedded at build time.
//
// Each shader library (squall_add_shader_library in cmake/SquallShaders.cmake) compiles its
// GLSL with glslang, validates the SPIR-V with spirv-val, reflects it with SPIRV-Cross and
// embeds the words in the binary. A library's generated source defines one function returning
// its table, declared with SQUALL_DECLARE_SHADER_LIBRARY(name).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace squall::shaders {

struct Embedded {
  const char* name;  // file name relative to the library's source folder, e.g. "triangle.vert"
  const uint32_t* words;
  size_t wordCount;
  std::span<const uint32_t> spirv() const { return {words, wordCount}; }
};

// Finds a shader by name; throws squall::Error listing what the library holds if absent.
const Embedded& find(std::span<const Embedded> library, std::string_view name);

}  // namespace squall::shaders

#define SQUALL_DECLARE_SHADER_LIBRARY(lib) \
  namespace squall::shaders {              \
  std::span<const Embedded> lib();         \
  }
