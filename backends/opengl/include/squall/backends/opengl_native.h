// squall — the OpenGL backend's native context, for benchmarks that compare the rhi against raw
// GL calls in the same context (tests/bench). Benchmarks only: techniques and tests never include
// this, and raw GL made here must leave the objects the rhi created alone.
//
// The context is current on the thread that created the device (the backend makes it current
// again on each of its calls); call makeCurrent before raw GL on another thread, and never use
// the context on two threads at once. Raw GL must leave as it found the state the backend sets
// once at creation (GL_FRAMEBUFFER_SRGB, GL_TEXTURE_CUBE_MAP_SEAMLESS, GL_PROGRAM_POINT_SIZE,
// glClipControl), leave the pixel pack/unpack buffer bindings at 0, and not touch the rhi's
// objects (the backend caches some of their state); the framebuffer, program, vertex array,
// buffer bindings and fixed-function state the backend sets itself before it uses them.
#pragma once

#include <squall/rhi/driver.h>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace squall::rhi {
class Device;
// Defined by the rhi (declared in driver.h too): the backend driver behind a device.
backend::Driver& driverOf(Device& device);
}  // namespace squall::rhi

namespace squall::backends::opengl {

// Each throws squall::Error when the driver is not the OpenGL backend's ("opengl" or "opengl33").

// Makes the device's context current on the calling thread (cheap when it already is).
void makeCurrent(rhi::backend::Driver& driver);
// The address of a GL entry point ("glDrawArrays") in the device's context; nullptr when the
// implementation has none. The same lookup the backend loads its own table with.
void* getProcAddress(rhi::backend::Driver& driver, const char* name);
// The GLSL the backend compiles for this SPIR-V module on its own (its bindings numbered as in
// gl_shader.cpp: uniform blocks from 1, the push constant block "sq_push" at uniform binding 0,
// storage blocks, textures and images from 0), so that raw GL compiles the same program text.
std::string glsl(rhi::backend::Driver& driver, std::span<const uint32_t> spirv, std::string_view name);

inline void makeCurrent(rhi::Device& device) { makeCurrent(rhi::driverOf(device)); }
inline void* getProcAddress(rhi::Device& device, const char* name) {
  return getProcAddress(rhi::driverOf(device), name);
}
inline std::string glsl(rhi::Device& device, std::span<const uint32_t> spirv, std::string_view name) {
  return glsl(rhi::driverOf(device), spirv, name);
}

}  // namespace squall::backends::opengl
