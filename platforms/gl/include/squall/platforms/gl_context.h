// squall platforms — headless OpenGL contexts.
//
// A context is created without a window on one of two platforms, chosen at run time:
//   * OSMesa (Mesa's off-screen library; removed from Mesa in 25.1),
//   * EGL without a window: EGL_MESA_platform_surfaceless, else EGL_EXT_platform_device.
// The libraries are loaded with dlopen: a machine without them gets a squall::Error naming the
// missing library, not a loader failure at start-up. Rendering always goes to framebuffer
// objects; the context's default framebuffer (if any) is never used.
#pragma once

#include <memory>
#include <string>

namespace squall::platforms::gl {

enum class Platform { OSMesa, EGL };

// The requested platform ("osmesa" or "egl"); when empty, $SQUALL_GL_PLATFORM; when that is
// unset too, OSMesa. Throws Error on any other value.
Platform choosePlatform(const std::string& requested);
const char* toString(Platform p);

struct ContextDesc {
  Platform platform = Platform::OSMesa;
  int major = 4, minor = 5;  // a core profile of this version (or a compatible later one)
  bool debug = true;         // ask for a debug context where the platform can
};

class Context {
 public:
  virtual ~Context() = default;
  // Makes the context current on the calling thread (cheap when it already is).
  virtual void makeCurrent() = 0;
  // The address of a GL function (nullptr when the implementation has none).
  virtual void* getProcAddress(const char* name) const = 0;
  // e.g. "OSMesa", "EGL surfaceless", "EGL device".
  virtual std::string platformName() const = 0;
  // Whether the platform was asked for (and accepted) a debug context flag.
  virtual bool debugFlagRequested() const = 0;
};

// Throws squall::Error naming the platform, the library and the reason.
std::unique_ptr<Context> createContext(const ContextDesc& desc);

}  // namespace squall::platforms::gl
