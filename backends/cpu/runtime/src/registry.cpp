// Translated shaders register here (a static Registration in each); the backend looks them up
// by the hash of the SPIR-V it is handed.
#include <squall/cpu/shader.h>

#include <mutex>
#include <vector>

namespace squall::cpu {

namespace {
struct Registry {
  std::mutex mutex;
  std::vector<const ShaderModule*> modules;
};
Registry& registry() {
  static Registry r;  // constructed on first use: registrations run during static initialisation
  return r;
}
}  // namespace

Registration::Registration(const ShaderModule& m) {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  r.modules.push_back(&m);
}

uint64_t moduleHash(const uint32_t* words, size_t count) {
  // FNV-1a 64 over the little-endian bytes; the translator computes the same.
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < count; ++i)
    for (int b = 0; b < 4; ++b) {
      h ^= (words[i] >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  return h;
}

const ShaderModule* findModule(const uint32_t* words, size_t count) {
  const uint64_t h = moduleHash(words, count);
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  for (const ShaderModule* m : r.modules)
    if (m->hash == h && m->wordCount == count) return m;
  return nullptr;
}

}  // namespace squall::cpu
