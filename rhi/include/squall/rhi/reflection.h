// squall rhi — what a shader module declares, read from its SPIR-V with SPIRV-Cross.
//
// Binding layouts are never written by hand: pipelines, bind-by-name and backends' descriptor
// layouts all come from this reflection. The build runs it on every shader too, so a shader
// outside squall's subset fails the build, not the first frame.
#pragma once

#include <squall/rhi/types.h>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace squall::rhi {

enum ShaderStage : uint32_t {
  kStageVertex = 1u << 0,
  kStageGeometry = 1u << 1,
  kStageFragment = 1u << 2,
  kStageCompute = 1u << 3,
};
const char* stageName(ShaderStage s);

enum class BindingType : uint8_t {
  UniformBuffer,   // uniform block (std140)
  StorageBuffer,   // buffer block (std430)
  SampledTexture,  // combined image sampler (sampler2D, sampler2DShadow, ...)
  StorageTexture,  // image2D, uimage2D, ...
};
const char* toString(BindingType t);

enum class ScalarType : uint8_t { Float, Int, Uint, Other };

struct BindingInfo {
  std::string name;  // blocks: the block (type) name, as in `uniform Camera {...} cam;` -> "Camera";
                    // textures: the variable name
  uint32_t set = 0;
  uint32_t binding = 0;
  BindingType type = BindingType::UniformBuffer;
  uint32_t stages = 0;          // ShaderStage bits that use it (merged across a pipeline)
  bool readOnly = false;        // storage: NonWritable
  bool writeOnly = false;       // storage: NonReadable
  uint64_t minSize = 0;         // buffers: the declared size (runtime arrays counted as empty)
  TextureType textureType = TextureType::Tex2D;  // textures
  bool depthCompare = false;    // sampler*Shadow
  ScalarType sampledType = ScalarType::Float;    // textures: float, int or uint sampler/image
  Format storageFormat = Format::Undefined;      // storage images: the layout(format) qualifier
};

struct InterfaceVariable {
  std::string name;
  uint32_t location = 0;
  ScalarType type = ScalarType::Float;
  uint32_t components = 1;  // vector size (matrices and arrays: per location)
  uint32_t locations = 1;   // locations the variable spans (arrays, matrices)
  bool flat = false;
};

enum class GeometryInput : uint8_t { None, Points, Lines, Triangles };
enum class GeometryOutput : uint8_t { None, Points, LineStrip, TriangleStrip };

struct ShaderReflection {
  std::string name;
  ShaderStage stage = kStageVertex;
  std::vector<BindingInfo> bindings;  // sorted by (set, binding)
  std::vector<InterfaceVariable> inputs;   // user inputs (no built-ins), sorted by location
  std::vector<InterfaceVariable> outputs;  // user outputs, sorted by location
  uint32_t pushConstantSize = 0;
  std::array<uint32_t, 3> workgroupSize{1, 1, 1};  // compute
  GeometryInput geometryInput = GeometryInput::None;
  GeometryOutput geometryOutput = GeometryOutput::None;
  uint32_t geometryMaxVertices = 0;
  uint32_t geometryInvocations = 1;
  uint32_t sharedMemoryBytes = 0;  // compute: total size of shared variables

  const BindingInfo* findBinding(std::string_view name) const;
};

// squall's limits on what a shader may declare (the subset every backend executes).
constexpr uint32_t kMaxBindingSets = 4;
constexpr uint32_t kMaxBindingsPerSet = 16;

// Checks the module with SPIRV-Tools' validator (Vulkan 1.2 rules). Throws Error naming the
// shader and quoting the validator on failure.
void validateSpirv(std::span<const uint32_t> words, std::string_view name);

// Reflects a valid module. Throws Error naming the shader for anything outside squall's subset:
// separate images/samplers, binding arrays, sets/bindings beyond the limits above, more than one
// entry point or one not called "main".
ShaderReflection reflectSpirv(std::span<const uint32_t> words, std::string_view name);

// A human-readable dump: the <shader>.spv.layout.txt the build writes beside each module
// (shaders/tools/embed_shaders.cpp).
std::string describe(const ShaderReflection& r);

}  // namespace squall::rhi
