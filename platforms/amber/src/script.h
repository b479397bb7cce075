// The parsed form of an AmberScript file: what the parser (parser.cpp) builds and the runner
// (runner.cpp) executes. Names are resolved to indices at parse time, so the runner never meets
// an undeclared name.
#pragma once

#include "layout.h"

#include <squall/amber.h>
#include <squall/rhi/types.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace squall::amber {

enum class ShaderStage { Vertex, Fragment, Compute };

struct ShaderDecl {
  std::string name;
  ShaderStage stage = ShaderStage::Vertex;
  int line = 0;
  std::vector<uint32_t> spirv;  // assembled or compiled at parse time
};

// The attachment formats of the subset (amber names them as Vulkan does).
enum class ImageFormat { None, B8G8R8A8Unorm, R8G8B8A8Unorm, R32G32B32A32Sfloat, D32Sfloat };

struct BufferDecl {
  std::string name;
  int line = 0;
  // A data buffer (DATA_TYPE): its type, layout and initial bytes.
  DataType type;
  Layout layout;
  std::vector<std::byte> bytes;
  uint64_t elements = 0;
  // An image (FORMAT buffer or IMAGE): its format and size (FORMAT buffers take the size of the
  // first pipeline that binds them as an attachment: amber_script.md, "Buffers").
  ImageFormat format = ImageFormat::None;
  uint32_t width = 0, height = 0;
  bool isImage() const { return format != ImageFormat::None; }
};

struct SamplerDecl {
  std::string name;
  int line = 0;
  rhi::SamplerDesc desc;
};

enum class BindKind { Color, Depth, Uniform, Storage, CombinedImageSampler };

struct Binding {
  BindKind kind = BindKind::Uniform;
  int buffer = -1;
  int sampler = -1;        // combined_image_sampler
  uint32_t set = 0, binding = 0;
  uint32_t location = 0;   // color
  int line = 0;
};

struct VertexData {
  int buffer = -1;
  uint32_t location = 0;
  bool perInstance = false;
  int line = 0;
};

struct PipelineDecl {
  std::string name;
  bool compute = false;
  int line = 0;
  int vertex = -1, fragment = -1, computeShader = -1;
  uint32_t width = 250, height = 250;  // FRAMEBUFFER_SIZE (amber's default 250x250)
  std::vector<Binding> bindings;
  std::vector<VertexData> vertexData;
  int indexBuffer = -1;
  bool depthTest = false, depthWrite = false;
  rhi::CompareOp depthCompare = rhi::CompareOp::Always;  // amber's default compare op
  std::optional<rhi::Viewport> viewport;
  // The colour attachments by location and the depth attachment (buffer indices, -1 none); a
  // graphics pipeline without a colour attachment gets one B8G8R8A8_UNORM buffer of its own.
  std::vector<int> colors;
  int depth = -1;
};

enum class Topology { PointList, LineList, LineStrip, TriangleList, TriangleStrip, TriangleFan };

enum class Compare { Eq, Ne, Lt, Le, Gt, Ge };

struct Tolerance {
  double value = 0;
  bool percent = false;
};

struct Command {
  enum Kind { SetClearColor, SetClearDepth, Clear, Compute, DrawRect, DrawGrid, DrawArray, ExpectBuffer, ExpectImage, ExpectEqBuffer, ExpectRmse, ExpectEmd };
  Kind kind = Clear;
  int line = 0;
  int pipeline = -1;
  // RUN compute
  uint32_t groups[3] = {1, 1, 1};
  // DRAW_RECT / DRAW_GRID (pixels), cells
  float x = 0, y = 0, w = 0, h = 0;
  uint32_t columns = 1, rows = 1;
  // DRAW_ARRAY
  Topology topology = Topology::TriangleList;
  bool indexed = false;
  uint32_t start = 0;
  std::optional<uint32_t> count;
  uint32_t instances = 1;
  // EXPECT
  int buffer = -1, other = -1;
  uint64_t offset = 0;              // buffer: IDX in bytes
  uint32_t px = 0, py = 0, pw = 1, ph = 1;  // image: IDX x y SIZE w h
  Compare compare = Compare::Eq;
  std::vector<Tolerance> tolerances;
  std::vector<std::string> values;  // buffer EXPECT: as written (parsed per the buffer's type)
  std::array<double, 4> rgba{0, 0, 0, 0};  // EQ_RGB(A) as written (0-255 or floats); CLEAR_COLOR
  float depth = 1.0f;                        // CLEAR_DEPTH
  bool hasAlpha = true;             // EQ_RGBA (EQ_RGB: false)
  std::string text;                 // the command as written, for messages
};

struct Script {
  std::string file;
  std::string skip;  // the first unsupported command or feature ("file:line: ..."), or empty
  std::vector<ShaderDecl> shaders;
  std::vector<BufferDecl> buffers;
  std::vector<SamplerDecl> samplers;
  std::vector<PipelineDecl> pipelines;
  std::vector<Command> commands;  // REPEAT blocks are unrolled
  // DEVICE_FEATURE / DEVICE_EXTENSION / INSTANCE_EXTENSION names and their lines.
  std::vector<std::pair<std::string, int>> features, extensions;
};

}  // namespace squall::amber
