#include <squall/platforms/gl_context.h>
#include <squall/rhi/types.h>

#include <cstdlib>
#include <string>

#include "platform_internal.h"

namespace squall::platforms::gl {

Platform platformFromEnv() {
  const char* v = std::getenv("SQUALL_GL_PLATFORM");
  if (!v || !*v) return Platform::OSMesa;
  const std::string s = v;
  if (s == "osmesa") return Platform::OSMesa;
  if (s == "egl") return Platform::EGL;
  throw Error("SQUALL_GL_PLATFORM='" + s + "' is not a GL platform (osmesa or egl)");
}

const char* toString(Platform p) { return p == Platform::OSMesa ? "osmesa" : "egl"; }

std::unique_ptr<Context> createContext(const ContextDesc& desc) {
  return desc.platform == Platform::OSMesa ? createOSMesaContext(desc) : createEGLContext(desc);
}

}  // namespace squall::platforms::gl
