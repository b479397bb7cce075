#include <squall/platforms/gl_context.h>
#include <squall/rhi/types.h>

#include <cstdlib>
#include <string>

#include "platform_internal.h"

namespace squall::platforms::gl {
namespace {

constexpr Platform kPlatforms[] = {
    {"osmesa", createOSMesaContext},
    {"egl", createEGLContext},
};

// The requested platform; when empty, $SQUALL_GL_PLATFORM; when that is unset too, the first.
const Platform& choosePlatform(const std::string& requested) {
  const char* env = std::getenv("SQUALL_GL_PLATFORM");
  const std::string s = !requested.empty() ? requested : env ? env : "";
  const char* where = !requested.empty() ? "platform" : "SQUALL_GL_PLATFORM";
  if (s.empty()) return kPlatforms[0];
  std::string names;
  for (const Platform& p : kPlatforms) {
    if (s == p.name) return p;
    names += (names.empty() ? "" : " or ") + std::string(p.name);
  }
  throw Error(std::string(where) + " '" + s + "' is not a GL platform (" + names + ")");
}

}  // namespace

std::span<const Platform> platforms() { return kPlatforms; }

const char* platformList() {
  static const std::string list = [] {
    std::string s;
    for (const Platform& p : kPlatforms) s += (s.empty() ? "" : ",") + std::string(p.name);
    return s;
  }();
  return list.c_str();
}

std::unique_ptr<Context> createContext(const ContextDesc& desc) { return choosePlatform(desc.platform).create(desc); }

}  // namespace squall::platforms::gl
