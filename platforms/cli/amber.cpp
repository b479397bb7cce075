// `squall amber FILE... [--backend B]`: runs AmberScript files (google/amber's format, the
// shader tests of Vulkan's CTS) through the rhi, per backend: each file passed, failed (the first
// failing EXPECT: its line, expected and actual values, the largest difference), skipped (the
// first command or feature squall or the device lacks) or error (a malformed script: file and
// line), then "N passed, N failed, N skipped" per backend. Exit 1 when any file failed or erred.
#include "commands.h"
#include "frame_io.h"

#include <squall/amber.h>
#include <squall/backends.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

namespace squall::cli {

namespace {

void printIndented(const std::string& text) {
  size_t b = 0;
  while (b <= text.size()) {
    size_t e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    std::printf("      %s\n", text.substr(b, e - b).c_str());
    b = e + 1;
  }
}

}  // namespace

int amber(const std::vector<std::string>& files, const std::string& backend, const std::string& platform, bool validation) {
  struct Parsed {
    std::shared_ptr<const amber::Script> script;
    std::string error;
  };
  std::vector<Parsed> parsed;
  for (const auto& f : files) {
    Parsed p;
    try {
      p.script = amber::parseFile(f);
    } catch (const std::exception& e) {
      p.error = e.what();
    }
    parsed.push_back(std::move(p));
  }
  const std::vector<std::string> backends = backend.empty() ? builtinBackends() : std::vector<std::string>{backend};
  bool anyFailed = false;
  for (const auto& name : backends) {
    const std::unique_ptr<rhi::Device> device = openListedBackend(name, backend, platform, validation);
    if (!device) continue;
    int passed = 0, failed = 0, skipped = 0;
    for (size_t i = 0; i < files.size(); ++i) {
      std::string status, message = parsed[i].error;
      if (parsed[i].script) {
        try {
          const amber::Result r = amber::run(*parsed[i].script, *device);
          status = amber::toString(r.status);
          message = r.message;
        } catch (const std::exception& e) {
          status = "error";
          message = e.what();
        }
      } else {
        status = "error";
      }
      if (status == "passed") ++passed;
      else if (status == "skipped") ++skipped;
      else ++failed;
      std::printf("  %-8s %s\n", status.c_str(), files[i].c_str());
      if (!message.empty() && status != "passed") printIndented(message);
    }
    std::printf("%s: %d passed, %d failed, %d skipped\n\n", name.c_str(), passed, failed, skipped);
    anyFailed = anyFailed || failed > 0;
  }
  return anyFailed ? 1 : 0;
}

}  // namespace squall::cli
