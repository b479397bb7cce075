#include "gl_internal.h"

#include <squall/rhi/types.h>

namespace squall::backends::opengl {

void loadGL(GL& gl, const platforms::gl::Context& ctx, bool gl45) {
  auto load = [&](auto& fn, const char* name, bool required) {
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(ctx.getProcAddress(name));
    if (!fn && required)
      throw Error(std::string("the OpenGL implementation (") + ctx.platformName() + ") has no " + name);
  };
#define SQ_LOAD_REQUIRED(name) load(gl.name, "gl" #name, true);
#define SQ_LOAD_45(name) load(gl.name, "gl" #name, gl45);
#define SQ_LOAD_OPTIONAL(name) load(gl.name, "gl" #name, false);
  SQ_GL_CORE33(SQ_LOAD_REQUIRED)
  SQ_GL_CORE45(SQ_LOAD_45)
  SQ_GL_DEBUG(SQ_LOAD_OPTIONAL)
#undef SQ_LOAD_REQUIRED
#undef SQ_LOAD_45
#undef SQ_LOAD_OPTIONAL
  if (!gl45) {
    // The 3.3 stand-in must not reach past 3.3 core even where the driver has more.
#define SQ_CLEAR(name) gl.name = nullptr;
    SQ_GL_CORE45(SQ_CLEAR)
#undef SQ_CLEAR
  }
}

}  // namespace squall::backends::opengl
