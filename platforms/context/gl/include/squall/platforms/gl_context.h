// squall platforms — headless OpenGL contexts.
//
// A context is created without a window on one of the platforms of platforms(), chosen at run
// time:
//   * "osmesa": OSMesa (Mesa's off-screen library; removed from Mesa in 25.1), the default,
//   * "egl": EGL without a window: EGL_MESA_platform_surfaceless, else EGL_EXT_platform_device.
// The libraries are loaded with dlopen: a machine without them gets a squall::Error naming the
// missing library, not a loader failure at start-up. Rendering always goes to framebuffer
// objects; the context's default framebuffer (if any) is never used.
//
// A new platform is a new Context class (a file beside osmesa_context.cpp) and one row of the
// list in gl_context.cpp; the GL backends, the registry and `squall devices` take their list
// from platforms().
#pragma once

#include <memory>
#include <span>
#include <string>

namespace squall::platforms::gl {

struct ContextDesc {
  // A name of platforms(); when empty, $SQUALL_GL_PLATFORM; when that is unset too, the first.
  std::string platform;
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

// The headless platforms, default first: the one list of them.
struct Platform {
  const char* name;  // its DeviceDesc::platform and $SQUALL_GL_PLATFORM value
  std::unique_ptr<Context> (*create)(const ContextDesc& desc);
};
std::span<const Platform> platforms();
// Their names, comma-separated, default first ("osmesa,egl"): BackendEntry::platforms of the GL
// backends.
const char* platformList();

// Throws squall::Error naming the platform, the library and the reason; or, for a platform
// name (or $SQUALL_GL_PLATFORM) that is not in platforms(), naming those that are.
std::unique_ptr<Context> createContext(const ContextDesc& desc);

}  // namespace squall::platforms::gl
