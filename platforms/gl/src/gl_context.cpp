#include <squall/platforms/gl_context.h>
#include <squall/rhi/types.h>

#include <cstdlib>
#include <string>

#include "platform_internal.h"

namespace squall::platforms::gl {

Platform choosePlatform(const std::string& requested) {
  const char* env = std::getenv("SQUALL_GL_PLATFORM");
  const std::string s = !requested.empty() ? requested : env ? env : "";
  const char* where = !requested.empty() ? "platform" : "SQUALL_GL_PLATFORM";
  if (s.empty() || s == "osmesa") return Platform::OSMesa;
  if (s == "egl") return Platform::EGL;
  throw Error(std::string(where) + " '" + s + "' is not a GL platform (osmesa or egl)");
}

const char* toString(Platform p) { return p == Platform::OSMesa ? "osmesa" : "egl"; }

std::unique_ptr<Context> createContext(const ContextDesc& desc) {
  return desc.platform == Platform::OSMesa ? createOSMesaContext(desc) : createEGLContext(desc);
}

}  // namespace squall::platforms::gl
