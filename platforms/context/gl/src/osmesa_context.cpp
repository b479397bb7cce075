// OSMesa: Mesa's off-screen rendering library (Mesa <= 25.0; llvmpipe behind it here).
#include <squall/rhi/types.h>

#include <GL/osmesa.h>
#include <dlfcn.h>

#include <array>
#include <string>

#include "platform_internal.h"

namespace squall::platforms::gl {

void* openLibrary(const char* const* names, const char* what) {
  std::string tried, last;
  for (const char* const* n = names; *n; ++n) {
    // Never closed: Mesa's libraries do not survive being unloaded and loaded again.
    if (void* h = dlopen(*n, RTLD_NOW | RTLD_LOCAL)) return h;
    const char* e = dlerror();
    last = e ? e : "";
    tried += (tried.empty() ? "" : ", ") + std::string(*n);
  }
  throw Error(std::string(what) + " is not available: could not load " + tried + " (" + last + ")");
}

namespace {

struct OSMesaApi {
  decltype(&::OSMesaCreateContextAttribs) createContextAttribs = nullptr;
  decltype(&::OSMesaDestroyContext) destroyContext = nullptr;
  decltype(&::OSMesaMakeCurrent) makeCurrent = nullptr;
  decltype(&::OSMesaGetCurrentContext) getCurrentContext = nullptr;
  decltype(&::OSMesaGetProcAddress) getProcAddress = nullptr;
};

const OSMesaApi& api() {
  static const OSMesaApi a = [] {
    static const char* const names[] = {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so", nullptr};
    void* h = openLibrary(names, "OSMesa (SQUALL_GL_PLATFORM=osmesa; Debian package libosmesa6)");
    OSMesaApi r;
    auto sym = [&](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(h, name));
      if (!fn) throw Error(std::string("OSMesa: libOSMesa has no ") + name);
    };
    sym(r.createContextAttribs, "OSMesaCreateContextAttribs");
    sym(r.destroyContext, "OSMesaDestroyContext");
    sym(r.makeCurrent, "OSMesaMakeCurrent");
    sym(r.getCurrentContext, "OSMesaGetCurrentContext");
    sym(r.getProcAddress, "OSMesaGetProcAddress");
    return r;
  }();
  return a;
}

class OSMesaContextImpl final : public Context {
 public:
  explicit OSMesaContextImpl(const ContextDesc& desc) : api_(api()) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, desc.major, OSMESA_CONTEXT_MINOR_VERSION,
                           desc.minor, 0};
    ctx_ = api_.createContextAttribs(attribs, nullptr);
    if (!ctx_)
      throw Error("OSMesa refused an OpenGL " + std::to_string(desc.major) + "." + std::to_string(desc.minor) +
                  " core context (OSMesaCreateContextAttribs returned null)");
    makeCurrent();
  }
  ~OSMesaContextImpl() override {
    // OSMesaDestroyContext unbinds a current context itself (OSMesaMakeCurrent(NULL, ...)
    // crashes Mesa 22.3's gallium OSMesa).
    api_.destroyContext(ctx_);
  }
  void makeCurrent() override {
    if (api_.getCurrentContext() == ctx_) return;
    // OSMesa needs a colour buffer to make a context current; squall renders to FBOs only.
    if (!api_.makeCurrent(ctx_, pixels_.data(), GL_UNSIGNED_BYTE, 1, 1))
      throw Error("OSMesaMakeCurrent failed");
  }
  void* getProcAddress(const char* name) const override {
    return reinterpret_cast<void*>(api_.getProcAddress(name));
  }
  std::string platformName() const override { return "OSMesa"; }
  // OSMesa has no context flags: debug output is enabled with glEnable(GL_DEBUG_OUTPUT).
  bool debugFlagRequested() const override { return false; }

 private:
  const OSMesaApi& api_;
  OSMesaContext ctx_ = nullptr;
  std::array<unsigned char, 16> pixels_{};
};

}  // namespace

std::unique_ptr<Context> createOSMesaContext(const ContextDesc& desc) {
  return std::make_unique<OSMesaContextImpl>(desc);
}

}  // namespace squall::platforms::gl
