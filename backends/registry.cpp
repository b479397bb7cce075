#include <squall/backends.h>
#include <squall/rhi/driver.h>

#include <algorithm>
#include <string>
#include <vector>

#if SQUALL_HAVE_VULKAN
#include <squall/backends/vulkan.h>
#endif
#if SQUALL_HAVE_OPENGL
#include <squall/backends/opengl.h>
#endif
#if SQUALL_HAVE_CPU
#include <squall/backends/cpu.h>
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
#if SQUALL_HAVE_CPU
  list.push_back(backends::cpu::entry());
#endif
  return list;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "none" : s;
}

std::vector<std::string> split(const char* list) {
  std::vector<std::string> out;
  std::string item;
  for (const char* c = list ? list : ""; ; ++c) {
    if (*c == ',' || *c == 0) {
      if (!item.empty()) out.push_back(item);
      item.clear();
      if (*c == 0) break;
    } else {
      item += *c;
    }
  }
  return out;
}

const rhi::backend::BackendEntry& find(const std::vector<rhi::backend::BackendEntry>& list, const std::string& name) {
  for (const auto& e : list)
    if (name == e.name) return e;
  throw Error("unknown backend '" + name + "'; built in: " + joined(builtinBackends()));
}

std::unique_ptr<rhi::Device> create(const rhi::backend::BackendEntry& e, const rhi::DeviceDesc& desc) {
  const auto platforms = split(e.platforms);
  if (!desc.platform.empty() && std::find(platforms.begin(), platforms.end(), desc.platform) == platforms.end())
    throw Error("backend '" + std::string(e.name) + "' has no platform '" + desc.platform + "'" +
                (platforms.empty() ? std::string(" (it has no choice of platform)") : "; it has: " + joined(platforms)));
  return std::make_unique<rhi::Device>(e.create(desc));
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
        return create(e, desc);
      } catch (const Error& err) {
        why += std::string("\n  ") + e.name + ": " + err.what();
      }
    }
    throw Error("no backend can be created here (built in: " + joined(builtinBackends()) + ")" + why);
  }
  return create(find(list, desc.backend), desc);
}

std::vector<std::string> backendPlatforms(const std::string& backend) { return split(find(entries(), backend).platforms); }

}  // namespace squall
