// The CPU backend's run-time compile path (jit.cpp): SPIR-V with no build-time translation.
#pragma once

#include <squall/cpu/shader.h>

#include <cstdint>
#include <span>
#include <string>

namespace squall::backends::cpu::jit {

// The native code of `words`: a build-time translation, one loaded earlier in this process, a
// pipeline-cache entry in `cacheFolder` (empty: defaultPipelineCache()), or one translated and
// compiled now. Throws rhi::Error naming the shader: a construct outside the supported subset
// (and which), no compiler, the compiler's first error.
const squall::cpu::ShaderModule* obtain(std::span<const uint32_t> words, const std::string& name,
                                        const std::string& cacheFolder);

}  // namespace squall::backends::cpu::jit
