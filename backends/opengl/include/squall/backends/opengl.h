// squall OpenGL backend: two registry entries from one backend.
//   "opengl"    OpenGL 4.5 core: compute, storage buffers/images, indirect draws.
//   "opengl33"  OpenGL 3.3 core, a stand-in for a lower-class platform: no compute, no storage
//               buffers or images, no indirect draws (reported so in its capabilities).
// The headless context comes from platforms/context/gl: DeviceDesc::platform one of its
// platforms() ("osmesa", the default, or "egl"); with none given, $SQUALL_GL_PLATFORM.
#pragma once

#include <squall/rhi/driver.h>

namespace squall::backends::opengl {

rhi::backend::BackendEntry entry45();
rhi::backend::BackendEntry entry33();

}  // namespace squall::backends::opengl
