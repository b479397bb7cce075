// Reflection and validation of SPIR-V, on modules compiled by the build (expected values are
// what the GLSL sources declare).
#include <squall/rhi/reflection.h>
#include <squall/shaders.h>

#include <gtest/gtest.h>

#include <vector>

SQUALL_DECLARE_SHADER_LIBRARY(squall_unit_shaders)

namespace squall::rhi {
namespace {

std::span<const uint32_t> spirv(const char* name) { return shaders::find(shaders::squall_unit_shaders(), name).spirv(); }

ShaderReflection reflect(const char* name) {
  validateSpirv(spirv(name), name);
  return reflectSpirv(spirv(name), name);
}

TEST(Reflection, ComputeBindingsAccessAndLayout) {
  const ShaderReflection r = reflect("reflect.comp");
  EXPECT_EQ(r.stage, kStageCompute);
  EXPECT_EQ(r.workgroupSize, (std::array<uint32_t, 3>{8, 4, 2}));
  EXPECT_EQ(r.pushConstantSize, 8u);
  EXPECT_EQ(r.sharedMemoryBytes, 64u * 4u);
  ASSERT_EQ(r.bindings.size(), 6u);

  const BindingInfo* params = r.findBinding("Params");
  ASSERT_NE(params, nullptr);
  EXPECT_EQ(params->type, BindingType::UniformBuffer);
  EXPECT_EQ(params->set, 0u);
  EXPECT_EQ(params->binding, 0u);
  EXPECT_EQ(params->minSize, 16u + 64u);  // std140: vec3 + float pack into 16 bytes, then a mat4

  const BindingInfo* in = r.findBinding("Input");
  ASSERT_NE(in, nullptr);
  EXPECT_EQ(in->type, BindingType::StorageBuffer);
  EXPECT_TRUE(in->readOnly);
  EXPECT_EQ(in->minSize, 0u);  // a runtime array only

  const BindingInfo* out = r.findBinding("Output");
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(out->set, 1u);
  EXPECT_EQ(out->binding, 3u);
  EXPECT_TRUE(out->writeOnly);
  EXPECT_EQ(out->minSize, 4u);  // uint count before the runtime array

  const BindingInfo* layers = r.findBinding("layers");
  ASSERT_NE(layers, nullptr);
  EXPECT_EQ(layers->type, BindingType::SampledTexture);
  EXPECT_EQ(layers->textureType, TextureType::Tex2DArray);
  EXPECT_FALSE(layers->depthCompare);

  const BindingInfo* shadow = r.findBinding("shadowMap");
  ASSERT_NE(shadow, nullptr);
  EXPECT_TRUE(shadow->depthCompare);

  const BindingInfo* volume = r.findBinding("volume");
  ASSERT_NE(volume, nullptr);
  EXPECT_EQ(volume->type, BindingType::StorageTexture);
  EXPECT_EQ(volume->textureType, TextureType::Tex3D);
  EXPECT_EQ(volume->storageFormat, Format::RGBA16F);
  EXPECT_TRUE(volume->writeOnly);

  // Sorted by (set, binding).
  for (size_t i = 1; i < r.bindings.size(); ++i) {
    const auto& a = r.bindings[i - 1];
    const auto& b = r.bindings[i];
    EXPECT_TRUE(a.set < b.set || (a.set == b.set && a.binding < b.binding));
  }
}

TEST(Reflection, StageInterfaces) {
  const ShaderReflection vs = reflect("interface.vert");
  ASSERT_EQ(vs.inputs.size(), 2u);
  EXPECT_EQ(vs.inputs[0].name, "position");
  EXPECT_EQ(vs.inputs[0].components, 3u);
  EXPECT_EQ(vs.inputs[1].type, ScalarType::Uint);
  EXPECT_EQ(vs.inputs[1].components, 2u);
  ASSERT_EQ(vs.outputs.size(), 2u);
  EXPECT_TRUE(vs.outputs[1].flat);

  const ShaderReflection fs = reflect("interface.frag");
  EXPECT_EQ(fs.stage, kStageFragment);
  ASSERT_EQ(fs.outputs.size(), 2u);
  EXPECT_EQ(fs.outputs[1].type, ScalarType::Uint);

  const ShaderReflection gs = reflect("points.geom");
  EXPECT_EQ(gs.geometryInput, GeometryInput::Points);
  EXPECT_EQ(gs.geometryOutput, GeometryOutput::TriangleStrip);
  EXPECT_EQ(gs.geometryMaxVertices, 4u);
  ASSERT_EQ(gs.inputs.size(), 1u);
  EXPECT_EQ(gs.inputs[0].components, 2u);  // the per-vertex array dimension is not a location count
  EXPECT_EQ(gs.inputs[0].locations, 1u);
}

TEST(Validation, RejectsGarbageWithTheShaderName) {
  const std::vector<uint32_t> garbage{0xdeadbeef, 1, 2, 3, 4};
  try {
    validateSpirv(garbage, "garbage.comp");
    FAIL() << "garbage accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.comp"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("magic"), std::string::npos) << e.what();
  }
  EXPECT_THROW(validateSpirv({}, "empty"), Error);
}

TEST(Validation, RejectsTruncatedAndCorruptedModules) {
  const auto good = spirv("fill.comp");
  std::vector<uint32_t> truncated(good.begin(), good.begin() + good.size() / 2);
  try {
    validateSpirv(truncated, "fill.comp (truncated)");
    FAIL() << "truncated module accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("spirv-val"), std::string::npos) << e.what();
  }
  // The id bound (word 3) set below the ids the module uses.
  std::vector<uint32_t> badBound(good.begin(), good.end());
  badBound[3] = 2;
  EXPECT_THROW(validateSpirv(badBound, "fill.comp (bad bound)"), Error);
}

TEST(Reflection, DescribeNamesEveryBinding) {
  const std::string text = describe(reflect("reflect.comp"));
  for (const char* name : {"Params", "Input", "Output", "layers", "shadowMap", "volume", "push constants: 8"})
    EXPECT_NE(text.find(name), std::string::npos) << name << " missing from:\n" << text;
}

}  // namespace
}  // namespace squall::rhi
