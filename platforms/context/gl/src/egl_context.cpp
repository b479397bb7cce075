// EGL without a window: EGL_MESA_platform_surfaceless, else the first EGL_EXT_platform_device
// device. The context is made current with no surface (EGL_KHR_surfaceless_context).
#include <squall/rhi/types.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "platform_internal.h"

namespace squall::platforms::gl {
namespace {

struct EGLApi {
  decltype(&::eglGetProcAddress) getProcAddress = nullptr;
  decltype(&::eglQueryString) queryString = nullptr;
  decltype(&::eglInitialize) initialize = nullptr;
  decltype(&::eglTerminate) terminate = nullptr;
  decltype(&::eglBindAPI) bindAPI = nullptr;
  decltype(&::eglChooseConfig) chooseConfig = nullptr;
  decltype(&::eglCreateContext) createContext = nullptr;
  decltype(&::eglDestroyContext) destroyContext = nullptr;
  decltype(&::eglMakeCurrent) makeCurrent = nullptr;
  decltype(&::eglGetCurrentContext) getCurrentContext = nullptr;
  decltype(&::eglGetError) getError = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay = nullptr;
  PFNEGLQUERYDEVICESEXTPROC queryDevices = nullptr;
};

const EGLApi& api() {
  static const EGLApi a = [] {
    static const char* const names[] = {"libEGL.so.1", "libEGL.so", nullptr};
    void* h = openLibrary(names, "EGL (SQUALL_GL_PLATFORM=egl; Debian packages libegl1 and libegl-mesa0)");
    EGLApi r;
    auto sym = [&](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(h, name));
      if (!fn) throw Error(std::string("EGL: libEGL has no ") + name);
    };
    sym(r.getProcAddress, "eglGetProcAddress");
    sym(r.queryString, "eglQueryString");
    sym(r.initialize, "eglInitialize");
    sym(r.terminate, "eglTerminate");
    sym(r.bindAPI, "eglBindAPI");
    sym(r.chooseConfig, "eglChooseConfig");
    sym(r.createContext, "eglCreateContext");
    sym(r.destroyContext, "eglDestroyContext");
    sym(r.makeCurrent, "eglMakeCurrent");
    sym(r.getCurrentContext, "eglGetCurrentContext");
    sym(r.getError, "eglGetError");
    r.getPlatformDisplay =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(r.getProcAddress("eglGetPlatformDisplayEXT"));
    r.queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(r.getProcAddress("eglQueryDevicesEXT"));
    return r;
  }();
  return a;
}

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

std::string eglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error 0x" + [&] { char b[16]; std::snprintf(b, sizeof b, "%x", unsigned(e)); return std::string(b); }();
  }
}

class EGLContextImpl final : public Context {
 public:
  explicit EGLContextImpl(const ContextDesc& desc) : api_(api()) {
    const char* clientExts = api_.queryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!api_.getPlatformDisplay)
      throw Error("EGL: no eglGetPlatformDisplayEXT (EGL_EXT_platform_base); cannot open a display without a window");
    if (hasExtension(clientExts, "EGL_MESA_platform_surfaceless")) {
      dpy_ = api_.getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      name_ = "EGL surfaceless";
    }
    if ((!dpy_ || !api_.initialize(dpy_, nullptr, nullptr)) && hasExtension(clientExts, "EGL_EXT_platform_device") &&
        api_.queryDevices) {
      dpy_ = EGL_NO_DISPLAY;
      EGLDeviceEXT devices[8];
      EGLint count = 0;
      if (api_.queryDevices(8, devices, &count) && count > 0) {
        dpy_ = api_.getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[0], nullptr);
        name_ = "EGL device";
        if (dpy_ && !api_.initialize(dpy_, nullptr, nullptr)) dpy_ = EGL_NO_DISPLAY;
      }
    }
    if (!dpy_)
      throw Error("EGL: neither EGL_MESA_platform_surfaceless nor EGL_EXT_platform_device gave a display (client "
                  "extensions: " + std::string(clientExts ? clientExts : "none") + ")");
    const char* dpyExts = api_.queryString(dpy_, EGL_EXTENSIONS);
    if (!hasExtension(dpyExts, "EGL_KHR_surfaceless_context"))
      fail("the " + name_ + " display lacks EGL_KHR_surfaceless_context");
    if (!api_.bindAPI(EGL_OPENGL_API)) fail("eglBindAPI(EGL_OPENGL_API) failed: " + eglErrorName(api_.getError()));
    EGLConfig config = nullptr;
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0, EGL_NONE};
    EGLint n = 0;
    if (!api_.chooseConfig(dpy_, configAttribs, &config, 1, &n) || n == 0) {
      if (!hasExtension(dpyExts, "EGL_KHR_no_config_context"))
        fail("the " + name_ + " display has no OpenGL config and no EGL_KHR_no_config_context");
      config = EGL_NO_CONFIG_KHR;
    }
    debug_ = desc.debug;
    const EGLint ctxAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, desc.major, EGL_CONTEXT_MINOR_VERSION, desc.minor,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                 EGL_CONTEXT_OPENGL_DEBUG, desc.debug ? EGL_TRUE : EGL_FALSE, EGL_NONE};
    ctx_ = api_.createContext(dpy_, config, EGL_NO_CONTEXT, ctxAttribs);
    if (!ctx_)
      fail(name_ + " refused an OpenGL " + std::to_string(desc.major) + "." + std::to_string(desc.minor) +
           " core context: " + eglErrorName(api_.getError()));
    makeCurrent();
  }
  ~EGLContextImpl() override { release(); }
  void makeCurrent() override {
    if (api_.getCurrentContext() == ctx_) return;
    if (!api_.makeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_))
      throw Error("eglMakeCurrent failed: " + eglErrorName(api_.getError()));
  }
  void* getProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(api_.getProcAddress(name));
  }
  std::string platformName() const override { return name_; }
  bool debugFlagRequested() const override { return debug_; }

 private:
  [[noreturn]] void fail(const std::string& why) {
    release();
    throw Error("EGL: " + why);
  }
  void release() {
    if (ctx_) {
      if (api_.getCurrentContext() == ctx_) api_.makeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      api_.destroyContext(dpy_, ctx_);
      ctx_ = EGL_NO_CONTEXT;
    }
    // The display is not terminated: EGL displays are per process and another squall context
    // may still be using it (eglTerminate would pull it from under that one).
  }

  const EGLApi& api_;
  EGLDisplay dpy_ = EGL_NO_DISPLAY;
  EGLContext ctx_ = EGL_NO_CONTEXT;
  bool debug_ = false;
  std::string name_;
};

}  // namespace

std::unique_ptr<Context> createEGLContext(const ContextDesc& desc) { return std::make_unique<EGLContextImpl>(desc); }

}  // namespace squall::platforms::gl
