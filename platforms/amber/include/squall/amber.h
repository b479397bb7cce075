// squall amber — a runner for AmberScript files (google/amber's `#!amber` format, the shader
// test format of Vulkan's CTS), through the rhi only.
//
//   auto script = squall::amber::parseFile("draw_rect.amber");   // throws Error "file:line: ..."
//   squall::amber::Result r = squall::amber::run(*script, device);
//   // r.status: Passed, Failed (r.message: the first failing EXPECT: line, expected, actual,
//   // largest difference) or Skipped (r.message: the first command or feature squall lacks)
//
// The subset and its semantics follow amber's docs/amber_script.md and src/verifier.cc (Vulkan
// conventions: framebuffer row 0 at the top, depth 0..1, buffer layouts as declared). What is
// implemented is listed in README.md, "squall amber". A malformed script (unknown command,
// missing END, an undeclared name, an EXPECT outside its buffer, a shader that does not compile,
// a truncated file) throws squall::Error naming the file and line; it never crashes.
#pragma once

#include <squall/rhi/device.h>

#include <memory>
#include <string>
#include <string_view>

namespace squall::amber {

struct Script;  // a parsed file (src/script.h)

enum class Status { Passed, Failed, Skipped };
const char* toString(Status s);

struct Result {
  Status status = Status::Passed;
  std::string message;  // Failed: "file:line: EXPECT ...: ..."; Skipped: "file:line: why"
};

// Parses a script; also assembles/compiles its shaders to SPIR-V (SPIRV-Tools, glslang), so a
// shader that does not compile is an error here, naming its line in the file. No device needed.
std::shared_ptr<const Script> parseFile(const std::string& path);
std::shared_ptr<const Script> parseText(std::string_view text, const std::string& fileName);

// The file name the script was parsed from, and why it is skipped before it runs (the first
// unsupported command or feature; empty when it can run as far as the parser knows).
const std::string& fileName(const Script& script);
const std::string& parseSkipReason(const Script& script);

// Runs the script's commands in order on the device and checks its EXPECTs. Errors that only
// show when running (the rhi refusing a pipeline, say) throw Error naming file and line.
// Validation messages of the device during the run (outside the conformance allow-list) fail it.
Result run(const Script& script, rhi::Device& device);

}  // namespace squall::amber
