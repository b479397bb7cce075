// opengl_native.h: the context behind an "opengl" device, for benchmarks against raw GL.
#include <squall/backends/opengl_native.h>
#include <squall/rhi/reflection.h>
#include <squall/rhi/types.h>

#include "gl_internal.h"

namespace squall::backends::opengl {

namespace {
GLDriver& glDriver(rhi::backend::Driver& driver) {
  auto* d = dynamic_cast<GLDriver*>(&driver);
  if (!d) throw Error("opengl_native: the device is not an OpenGL device");
  return *d;
}
}  // namespace

void makeCurrent(rhi::backend::Driver& driver) { glDriver(driver).context().current(); }

void* getProcAddress(rhi::backend::Driver& driver, const char* name) {
  return glDriver(driver).context().platform->getProcAddress(name);
}

std::string glsl(rhi::backend::Driver& driver, std::span<const uint32_t> spirv, std::string_view name) {
  GLDriver& d = glDriver(driver);
  auto shader = d.createShader(spirv, rhi::reflectSpirv(spirv, name));
  return static_cast<GLShader&>(*shader).glsl;
}

}  // namespace squall::backends::opengl
