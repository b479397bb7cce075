#include <squall/backends.h>
#include <squall/rhi/driver.h>

#include <string>
#include <vector>

#if SQUALL_HAVE_VULKAN
#include <squall/backends/vulkan.h>
#endif
#if SQUALL_HAVE_OPENGL
#include <squall/backends/opengl.h>
#endif

namespace squall {
namespace {

std::vector<rhi::backend::BackendEntry> entries() {
  std::vector<rhi::backend::BackendEntry> list;
#if SQUALL_HAVE_VULKAN
  list.push_back(backends::vulkan::entry());
#endif
#if SQUALL_HAVE_OPENGL
  list.push_back(backends::opengl::entry45());
  list.push_back(backends::opengl::entry33());
#endif
  return list;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "none" : s;
}

}  // namespace

std::vector<std::string> builtinBackends() {
  std::vector<std::string> names;
  for (const auto& e : entries()) names.emplace_back(e.name);
  return names;
}

std::unique_ptr<rhi::Device> createDevice(const rhi::DeviceDesc& desc) {
  const auto list = entries();
  if (desc.backend.empty()) {
    std::string why;
    for (const auto& e : list) {
      try {
        return std::make_unique<rhi::Device>(e.create(desc));
      } catch (const Error& err) {
        why += std::string("\n  ") + e.name + ": " + err.what();
      }
    }
    throw Error("no backend can be created here (built in: " + joined(builtinBackends()) + ")" + why);
  }
  for (const auto& e : list) {
    if (desc.backend == e.name) return std::make_unique<rhi::Device>(e.create(desc));
  }
  throw Error("unknown backend '" + desc.backend + "'; built in: " + joined(builtinBackends()));
}

}  // namespace squall
