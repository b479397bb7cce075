// squall conformance — what every backend must render, checked against the maths of each case.
//
// Usage:
//
//   auto device = squall::createDevice({.backend = "vulkan", .validation = true});
//   for (const conformance::Case& c : conformance::cases()) {
//     conformance::Result r = conformance::runCase(c, *device, conformance::defaultOutputDir());
//     // r.status, r.maxError r.errorUnit, r.message, r.artifacts (failure images), r.outputs
//   }
//
// Two backends' results of one case compared with each other (the agreement tests, and the
// "vs vulkan" column of `squall conformance`):
//
//   conformance::AgreementResult a = conformance::compareBackends(vulkanResult, openglResult,
//       {.referenceBackend = "vulkan", .otherBackend = "opengl", .caseName = c.name});
//
// A case is one function written once for every backend. Its expected values come from the maths
// of the case (never from a backend), and the tolerance it uses is written beside it with the
// reason. A case whose capability the device lacks is Skipped, with the reason, never Passed.
// runCase turns anything the case throws into Failed, and fails the case on any validation or
// debug message the device reports that is not in backends/conformance/validation-allowlist.txt.
//
// Writing a case (see src/cases_*.cpp):
//
//   Result clearSomething(Context& ctx) {
//     ctx.requireFormat(Format::RGBA16F, rhi::kFormatRenderTarget, "colour attachment");  // skips
//     rhi::Texture t = ctx.texture({...});      // owned by the case, destroyed after it
//     ...
//     ctx.compareExact(ctx.device().readTexture(t), expected, "clear");
//     return ctx.result();
//   }
#pragma once

#include <squall/rhi/device.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace squall::conformance {

enum class Status { Passed, Failed, Skipped };
const char* toString(Status s);

// Expected images: per texel, per channel, the value a shader would read back (linear for sRGB,
// [-1, 1] for snorm, the integer for integer formats). Rows top first, like rhi::ImageData.
struct Image {
  uint32_t width = 0, height = 0, channels = 4;
  std::vector<double> values;

  Image() = default;
  Image(uint32_t w, uint32_t h, uint32_t c, std::array<double, 4> fill = {0, 0, 0, 0});
  double& at(uint32_t x, uint32_t y, uint32_t c) { return values[(size_t(y) * width + x) * channels + c]; }
  double at(uint32_t x, uint32_t y, uint32_t c) const {
    return values[(size_t(y) * width + x) * channels + c];
  }
  void set(uint32_t x, uint32_t y, std::array<double, 4> v);
};
// A device image's values as a shader would read them back: every texel decoded (RGBA16F to
// floats, sRGB to linear, ...).
Image decodeImage(const rhi::ImageData& image);
// Bilinear filtering of a texel grid (clamp-to-edge addressing) at texture coordinate u, v in
// texels (texel centres at i + 0.5), the way Vulkan/GL define LINEAR filtering.
std::array<double, 4> bilinearClamp(const Image& texels, double u, double v);

enum class Unit {
  Native,   // by the result's format: 8-bit levels of the stored code for 8-bit normalised
            // formats (sRGB: of the encoded value), exact integers, absolute for floats
  Abs,      // absolute error of the decoded value
  Levels8,  // absolute error of the decoded value, in 1/255 steps (filtering of 8-bit data)
  Ulp,      // float32 units in the last place
};

struct Tolerance {
  double threshold = 0;  // per channel, in unit: a channel fails when its error exceeds this
  size_t budget = 0;     // pixels allowed to fail
  Unit unit = Unit::Native;
};

// A device result that a check compared with its expectation (compareExact, compareImage,
// expectBytes record one each), kept so that the results of two backends for the same case can be
// compared with each other (compareBackends), with the tolerance the check applied.
struct Output {
  std::string what;               // the check's name; made unique within the case (" #2", ...)
  rhi::ImageData image;           // an image result (format Undefined for a buffer)
  std::vector<std::byte> bytes;   // a buffer result
  bool exact = true;              // the check demanded identical bits (compareExact, expectBytes)
  Tolerance tolerance;            // otherwise compareImage's threshold, budget and unit
  uint32_t channels = 0;          // image channels the check compared (0: all of the format's)
  bool isImage() const { return image.format != rhi::Format::Undefined; }
};

struct Result {
  Status status = Status::Passed;
  double maxError = 0;    // the largest error measured, in errorUnit
  std::string errorUnit;  // "abs", "ulp", "8-bit levels", "px" ...; empty when nothing was measured
  std::string message;    // why it failed or was skipped; notes
  std::vector<std::string> artifacts;  // image files written (result, expected, difference)
  std::vector<Output> outputs;         // the device results the checks compared, in check order
};

class Context;

struct Case {
  std::string name;         // e.g. "clear_rgba8"; tests are named "<backend>.<name>"
  std::string description;  // one line
  Result (*run)(Context&);
};

// Every case, in a fixed order (an explicit table: no static registrars).
const std::vector<Case>& cases();
const Case* findCase(std::string_view name);

// Runs one case on a device: any thrown squall::Error or std::exception becomes Failed with its
// message; then the device's messages are drained and any not allow-listed fails the case.
Result runCase(const Case& c, rhi::Device& device, const std::filesystem::path& outputDir);

// $SQUALL_TEST_OUTPUT, or <cwd>/conformance-output.
std::filesystem::path defaultOutputDir();

// Writes width x height pixels of `channels` (1-4) floats, row by row from the top, to a .png
// (values in [0, 1], 8 bits) or an .exr (32-bit float; Y, RG, RGB or RGBA). Written beside the
// target and renamed when complete. Returns "" or an error naming the file.
std::string writeImageFile(const std::filesystem::path& path, uint32_t width, uint32_t height, uint32_t channels,
                           const float* pixels);

// What readImageFile found in a file: its pixels (PNG: the 8-bit codes / 255, as stored, not
// linearised; EXR: the values) and how they were stored ("png 8-bit", "exr float32",
// "exr half"...; EXR channels in the order Y, or R, G, B, A).
struct ImageFile {
  Image pixels;
  std::string storage;
};
// Reads a .png or .exr (the inverse of writeImageFile, for tests that check what was written).
// Throws squall::Error naming the file and what is wrong (missing, unreadable, mixed EXR channel
// types, channels other than Y/RGB/RGBA).
ImageFile readImageFile(const std::filesystem::path& path);

// ---------------------------------------------------------------------------------------------
// Agreement between backends: the outputs of one case on two backends compared with each other
// directly (not through the maths), e.g. OpenGL against Vulkan.
//
// Each output present in both results is compared under the tolerance its check applied:
//  - exact checks (compareExact, expectBytes) demand identical bits from both backends;
//  - compareImage outputs: the same threshold, unit and pixel budget, applied to the difference
//    between the two backends. Not twice the threshold, although two backends each within t of
//    the maths may differ by up to 2t: with 2t the agreement would follow from the two
//    conformance results and could never fail on its own. With t, two backends that lean to
//    opposite sides of the allowed error are reported; the tolerances are written for
//    implementation freedom such as rounding to a neighbouring code, which moves a result by up
//    to t from the exact value, and two results each correctly rounded either way are within t
//    of each other too.
// Differences are measured per channel in the unit of the check: for exact checks the format's
// native unit (8-bit levels of the stored code for 8-bit unorm/sRGB/snorm, absolute for floats,
// the integer difference for integer formats); for buffers, the 32-bit words that differ.
// Outputs of one backend only are not compared; a case skipped on either backend, or with no
// output in common, is Skipped.
struct OutputAgreement {
  std::string what;
  bool agrees = true;
  double maxDifference = 0;  // in unit
  std::string unit;          // "8-bit levels", "abs", "ulp", "words differing" ...
  size_t differing = 0;      // texels or pixels beyond the tolerance (exact: whose bits differ), or words
  size_t total = 0;          // texels or words compared
  std::string message;       // the tolerance and the first differences
};

struct AgreementResult {
  Status status = Status::Skipped;
  std::vector<OutputAgreement> outputs;  // those compared, in the reference's order
  std::vector<std::pair<std::string, double>> maxDifference;  // per unit, in first-use order
  std::string message;                   // why it failed or was skipped; outputs not compared
  std::vector<std::string> artifacts;    // images written for disagreeing image outputs
  // "0 8-bit levels", "1 8-bit levels, 0 abs", or "-" when nothing was compared.
  std::string summary() const;
};

struct AgreementOptions {
  std::string referenceBackend = "reference";
  std::string otherBackend = "other";
  std::string caseName = "case";
  // Where to write, for each disagreeing image output, both images and their difference
  // (<outputDir>/agreement/<other>-vs-<reference>/<case>/<what>.{<reference>,<other>,difference}.*);
  // empty: write nothing.
  std::filesystem::path outputDir;
};

AgreementResult compareBackends(const Result& reference, const Result& other, const AgreementOptions& options = {});

// ---------------------------------------------------------------------------------------------
// The validation allow-list (validation-allowlist.txt, embedded at build time).
struct AllowedMessage {
  std::string id;      // a message id, e.g. "VUID-vkCmdDraw-None-08600" or "UNASSIGNED-..."
  std::string reason;  // why it is allowed
};
const std::vector<AllowedMessage>& validationAllowList();
// Parses the list's text; throws Error naming the line for an entry without a reason.
std::vector<AllowedMessage> parseAllowList(std::string_view text, std::string_view fileName);
// Whether a message (one line, starting with its id) is allowed by the list.
bool isAllowed(std::string_view message, std::span<const AllowedMessage> list);

// What a case is given: the device, resources that die with the case, checks that record the
// largest error, and image comparisons that write result/expected/difference images on failure.
class Context {
 public:
  Context(rhi::Device& device, std::filesystem::path outputDir, std::string caseName);
  ~Context();  // destroys every resource the case created through it
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  rhi::Device& device() { return device_; }
  const rhi::Capabilities& caps() const { return device_.caps(); }
  std::string backend() const;
  const std::string& caseName() const { return caseName_; }
  const std::filesystem::path& outputDir() const { return outputDir_; }

  // Skipping: ends the case as Skipped with the reason (throws; runCase catches it).
  [[noreturn]] void skip(std::string reason);
  void require(bool supported, std::string_view what);
  void requireFormat(rhi::Format format, uint32_t formatCaps, std::string_view use);

  // Resources owned by the case.
  rhi::Buffer buffer(const rhi::BufferDesc& desc, std::span<const std::byte> data = {});
  rhi::Texture texture(const rhi::TextureDesc& desc);
  rhi::Sampler sampler(const rhi::SamplerDesc& desc);
  rhi::Shader shader(std::string_view file);  // from the conformance shader library, cached
  rhi::Pipeline pipeline(const rhi::GraphicsPipelineDesc& desc);
  rhi::Pipeline pipeline(const rhi::ComputePipelineDesc& desc);
  rhi::SubmitId submitAndWait(rhi::CommandList&& commands);

  // Checks. Each records a failure in the case's message and returns whether it passed.
  void fail(std::string message);
  void note(std::string message);
  bool check(bool ok, std::string_view what);
  bool expectEqual(uint64_t got, uint64_t expected, std::string_view what);
  bool expectNear(double got, double expected, double tolerance, std::string_view unit,
                  std::string_view what);
  bool expectUlp(float got, float expected, uint32_t maxUlp, std::string_view what);
  // Byte-exact; on failure quotes the first differing 32-bit words.
  bool expectBytes(std::span<const std::byte> got, std::span<const std::byte> expected,
                   std::string_view what);
  // f must throw squall::Error whose message contains every string of mustMention.
  bool expectError(const std::function<void()>& f, std::vector<std::string> mustMention,
                   std::string_view what);

  // Bit-exact texel comparison (integer formats, copies, exact encodings).
  bool compareExact(const rhi::ImageData& got, const rhi::ImageData& expected, std::string_view what);
  // Per-channel threshold with a budget of failing pixels.
  bool compareImage(const rhi::ImageData& got, const Image& expected, const Tolerance& tol,
                    std::string_view what);

  // The largest error seen so far in a unit (recorded by every check).
  void recordError(double error, std::string_view unit);
  bool failed() const { return failed_; }
  Result result() const;

  // Keeps a device result for compareBackends (the checks above call it); returns the name it
  // was kept under: what, or what + " #n" when the case already kept an output of that name.
  std::string recordOutput(Output output);

 private:
  struct Owned;
  void writeFailureImages(const rhi::ImageData& got, const Image& expected, const Image& diff,
                          double maxError, std::string_view what);

  rhi::Device& device_;
  std::filesystem::path outputDir_;
  std::string caseName_;
  std::unique_ptr<Owned> owned_;
  std::map<std::string, rhi::Shader, std::less<>> shaders_;
  bool failed_ = false;
  std::vector<std::string> messages_;
  std::vector<std::string> artifacts_;
  std::vector<Output> outputs_;
  std::vector<std::pair<std::string, double>> errors_;  // per unit, in first-use order
};

}  // namespace squall::conformance
