#include <squall/rhi/types.h>
#include <squall/shaders.h>

#include <string>

namespace squall::shaders {

const Embedded& find(std::span<const Embedded> library, std::string_view name) {
  for (const auto& s : library)
    if (name == s.name) return s;
  std::string names;
  for (const auto& s : library) names += std::string(names.empty() ? "" : ", ") + s.name;
  throw Error("no embedded shader '" + std::string(name) + "' (the library has: " + names + ")");
}

}  // namespace squall::shaders
