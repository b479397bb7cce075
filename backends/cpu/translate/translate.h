// The CPU backend's SPIR-V -> C++ translator, as a library: squall_cpu_translate (build time)
// and the run-time compile path (a module with no native code, at Device::createShader) call it.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace squall::cpu::translate {

// A module that cannot be translated; what() reads "shader '<name>': ...".
struct TranslateError : std::runtime_error {
  TranslateError(std::string shaderName, std::string what);
  std::string shader;
};

// A construct outside the subset the CPU runtime executes (64-bit types, specialization
// constants, ...): `construct` names it.
struct UnsupportedConstruct : TranslateError {
  UnsupportedConstruct(const std::string& shaderName, std::string what);
  std::string construct;
};

// One validated SPIR-V module -> one C++ source for the CPU runtime (squall/cpu/shader.h): a
// `Shader` struct in a namespace named by the module's hash and a static registration of its
// ShaderModule under `shaderName`. Throws TranslateError / UnsupportedConstruct.
std::string translateModule(const std::vector<uint32_t>& words, const std::string& shaderName);

// FNV-1a 64 over the module's little-endian bytes: the hash the registry looks modules up by
// (runtime/src/registry.cpp computes the same).
uint64_t moduleHash(const std::vector<uint32_t>& words);

}  // namespace squall::cpu::translate
