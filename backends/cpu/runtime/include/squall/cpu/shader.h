// squall CPU backend — the runtime that translated shaders are written against.
//
// Every shader of every shader library is translated at build time to C++ (backends/cpu/tools/
// translate.cpp, on SPIRV-Cross's C++ backend) and compiled against this header. A translated
// shader is one struct `Shader` deriving from the invocation base of its stage (the built-in
// variables are its members), holding its resources by reference (blocks) or by value (texture
// and image descriptors), its private globals and its stage inputs/outputs. A ShaderModule
// describes it (name, SPIR-V hash, stage facts, type-erased construct/main) and registers it, so
// the backend finds native code for a SPIR-V module handed to Device::createShader.
//
// GLSL's built-in functions are GLM's (vectors, matrices, maths, packing), plus what GLM lacks:
// textures and images (images.h, included at the end), atomics, barriers, derivatives.
#pragma once

#ifndef GLM_FORCE_SWIZZLE
#define GLM_FORCE_SWIZZLE  // v.xy() as functions: SPIRV-Cross's C++ backend emits swizzles so
#endif
// Not GLM_FORCE_CTOR_INIT: it makes GLM's copy constructors user-provided, which changes how
// vectors are passed and returned — linked with code built without it (the technique layer),
// GLM's inline functions disagree on the ABI and corrupt the stack (found by ASan).
#include <glm/glm.hpp>

#include <squall/cpu/fastmath.h>
#include <squall/rhi/reflection.h>
#include <squall/rhi/types.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace glm {
// GLSL's not(bvec), which SPIRV-Cross emits as `not(v)`, i.e. `!(v)` in C++.
template <length_t L, qualifier Q>
vec<L, bool, Q> operator!(const vec<L, bool, Q>& v) {
  return not_(v);
}
}  // namespace glm

namespace squall::cpu {

// ---------------------------------------------------------------------------------------------
// Diagnostics (execution.cpp). Every access through a runtime array, a strided array or an image
// is checked: out of bounds, a read returns zero and a write is discarded (robust access), and
// on a device with validation on the first such access of a submission is reported, naming the
// shader, the invocation and the resource.
namespace detail {
// Bytes from p to the end of the bound buffer range that contains p (0: none contains it).
size_t boundBytesFrom(const void* p);
void reportOutOfBounds(const char* what, const void* base, size_t index, size_t count);
void barrier();
void emitVertex();
void endPrimitive();
// Zeroed scratch storage that absorbs an out-of-bounds access.
void* scratch(size_t bytes);
// The four values of `bytes` bytes at `mine` of the invocations of this invocation's 2x2 quad
// (lanes: 0 top-left, 1 top-right, 2 bottom-left, 3 bottom-right), in lockstep; `lane` gets
// this invocation's lane. Only in fragment shaders (execution.cpp).
void quadExchange(const void* mine, void* all, size_t bytes, uint32_t& lane);
// Whether the calling invocation is a helper (a quad's lane outside the primitive, run for
// derivatives only; execution.cpp, from setInvocation). Its stores and atomics have no effect
// (Vulkan spec, "Helper Invocations"): atomics below and imageStore (images.h) check it; the
// translator guards a fragment shader's storage-buffer stores by gl_HelperInvocation.
bool helperInvocation();

template <class T>
T& absorb() {
  return *static_cast<T*>(scratch(sizeof(T)));
}
}  // namespace detail

// `T name[]` at the end of a buffer block: its length is what the bound range leaves.
template <class T, size_t Stride>
struct RuntimeArray {
  static_assert(sizeof(T) <= Stride, "array stride smaller than its element");
  size_t count() const { return detail::boundBytesFrom(this) / Stride; }
  int32_t length() const { return int32_t(count()); }
  T& operator[](size_t i) {
    const std::byte* base = reinterpret_cast<const std::byte*>(this);
    if ((i + 1) * Stride > detail::boundBytesFrom(base) + (Stride - sizeof(T))) {
      detail::reportOutOfBounds("runtime array", this, i, count());
      return detail::absorb<T>();
    }
    return *reinterpret_cast<T*>(reinterpret_cast<std::byte*>(this) + i * Stride);
  }
  const T& operator[](size_t i) const { return const_cast<RuntimeArray&>(*this)[i]; }
};

// `T name[N]` in a block whose ArrayStride is not sizeof(T) (std140 float arrays, ...).
template <class T, size_t N, size_t Stride>
struct Strided {
  static_assert(sizeof(T) <= Stride, "array stride smaller than its element");
  alignas(4) std::byte data[N * Stride];
  static constexpr int32_t length() { return int32_t(N); }
  T& operator[](size_t i) {
    if (i >= N) {
      detail::reportOutOfBounds("array", this, i, N);
      return detail::absorb<T>();
    }
    return *reinterpret_cast<T*>(data + i * Stride);
  }
  const T& operator[](size_t i) const { return const_cast<Strided&>(*this)[i]; }
  operator std::array<T, N>() const {
    std::array<T, N> a;
    for (size_t i = 0; i < N; ++i) std::memcpy(&a[i], data + i * Stride, sizeof(T));
    return a;
  }
  Strided& operator=(const std::array<T, N>& a) {
    for (size_t i = 0; i < N; ++i) std::memcpy(data + i * Stride, &a[i], sizeof(T));
    return *this;
  }
};

// A column-major matrix in a block whose MatrixStride is not the column size (std140 mat3).
template <int C, int R, size_t Stride>
struct StridedMat {
  using Column = glm::vec<R, float>;
  using Matrix = glm::mat<C, R, float>;
  alignas(4) std::byte data[C * Stride];
  Column& operator[](size_t c) { return *reinterpret_cast<Column*>(data + c * Stride); }
  const Column& operator[](size_t c) const { return *reinterpret_cast<const Column*>(data + c * Stride); }
  operator Matrix() const {
    Matrix m;
    for (int c = 0; c < C; ++c) m[c] = (*this)[c];
    return m;
  }
  StridedMat& operator=(const Matrix& m) {
    for (int c = 0; c < C; ++c) (*this)[c] = m[c];
    return *this;
  }
};

// Products with a strided matrix are its value's: SPIRV-Cross emits `m * v` on the block member
// itself (amber-compute_mat2x2: a std140 mat2 times a vec2). The third overload is the more
// specialized one when both operands are strided (C++ partial ordering), so no call is ambiguous.
template <int C, int R, size_t S, class T>
auto operator*(const StridedMat<C, R, S>& m, const T& x) -> decltype(typename StridedMat<C, R, S>::Matrix(m) * x) {
  return typename StridedMat<C, R, S>::Matrix(m) * x;
}
template <class T, int C, int R, size_t S>
auto operator*(const T& x, const StridedMat<C, R, S>& m) -> decltype(x * typename StridedMat<C, R, S>::Matrix(m)) {
  return x * typename StridedMat<C, R, S>::Matrix(m);
}
template <int C1, int R1, size_t S1, int C2, int R2, size_t S2>
auto operator*(const StridedMat<C1, R1, S1>& a, const StridedMat<C2, R2, S2>& b) {
  return typename StridedMat<C1, R1, S1>::Matrix(a) * typename StridedMat<C2, R2, S2>::Matrix(b);
}

// ---------------------------------------------------------------------------------------------
// Textures as the runtime sees them: tightly packed texels, mip by mip, each mip layer by layer
// (3D: slice by slice).
struct TextureData {
  rhi::Format format = rhi::Format::Undefined;
  rhi::TextureType type = rhi::TextureType::Tex2D;
  uint32_t width = 1, height = 1, depth = 1, layers = 1, mips = 1;
  uint32_t texelBytes = 0;
  std::byte* bytes = nullptr;
  std::array<size_t, 16> mipOffset{};  // byte offset of each mip

  uint32_t mipWidth(uint32_t m) const { return rhi::mipExtent(width, m); }
  uint32_t mipHeight(uint32_t m) const { return rhi::mipExtent(height, m); }
  uint32_t mipDepth(uint32_t m) const { return type == rhi::TextureType::Tex3D ? rhi::mipExtent(depth, m) : 1; }
  // Array layers (cube: 6 faces; 3D: the mip's slices).
  uint32_t mipLayers(uint32_t m) const { return type == rhi::TextureType::Tex3D ? mipDepth(m) : layers; }
  std::byte* texel(uint32_t mip, uint32_t layer, uint32_t x, uint32_t y) const {
    return bytes + mipOffset[mip] + ((size_t(layer) * mipHeight(mip) + y) * mipWidth(mip) + x) * texelBytes;
  }
};

// What a sampled-texture or storage-image binding resolves to.
struct TextureBinding {
  const TextureData* texture = nullptr;
  rhi::SamplerDesc sampler;  // sampled textures
  uint32_t baseMip = 0, mipCount = 1, baseLayer = 0, layerCount = 1;
  const char* name = "";
};

// Texel encodings (texels.cpp): every rhi::Format as float / int / uint vectors.
glm::vec4 loadTexelFloat(rhi::Format f, const std::byte* p);
// The decoder loadTexelFloat uses for f (chosen once where many texels of one format are read).
using TexelLoader = glm::vec4 (*)(const std::byte* p);
TexelLoader texelLoader(rhi::Format f);
glm::uvec4 loadTexelUint(rhi::Format f, const std::byte* p);
void storeTexelFloat(rhi::Format f, std::byte* p, const glm::vec4& v);
void storeTexelUint(rhi::Format f, std::byte* p, const glm::uvec4& v);

// ---------------------------------------------------------------------------------------------
// The resources of one draw or dispatch, resolved (set, binding) -> memory.
class Bindings {
 public:
  static constexpr uint32_t kSlots = rhi::kMaxBindingSets * rhi::kMaxBindingsPerSet;
  struct Buffer {
    std::byte* data = nullptr;
    size_t size = 0;
    const char* name = "";
  };

  template <class T>
  T& buffer(uint32_t set, uint32_t binding) const {
    return *reinterpret_cast<T*>(buffers[slot(set, binding)].data);
  }
  template <class T>
  T& push() const {
    return *reinterpret_cast<T*>(const_cast<std::byte*>(pushData));
  }
  template <class T>
  T texture(uint32_t set, uint32_t binding) const {
    return T(&textures[slot(set, binding)]);
  }
  static uint32_t slot(uint32_t set, uint32_t binding) { return set * rhi::kMaxBindingsPerSet + binding; }

  std::array<Buffer, kSlots> buffers{};
  std::array<TextureBinding, kSlots> textures{};
  alignas(16) std::byte pushData[256]{};
};

// ---------------------------------------------------------------------------------------------
// Invocation bases: the built-in variables of each stage.
struct ComputeInvocation {
  glm::uvec3 gl_GlobalInvocationID{0}, gl_LocalInvocationID{0}, gl_WorkGroupID{0}, gl_NumWorkGroups{0};
  glm::uvec3 gl_WorkGroupSize{1};
  uint32_t gl_LocalInvocationIndex = 0;
  static void barrier() { detail::barrier(); }
  static void memoryBarrier() {}  // invocations of a workgroup share one coherent memory
  static void memoryBarrierShared() {}
  static void memoryBarrierBuffer() {}
  static void memoryBarrierImage() {}
  static void groupMemoryBarrier() {}
};

struct VertexInvocation {
  int32_t gl_VertexID = 0;    // gl_VertexIndex: with the base vertex
  int32_t gl_InstanceID = 0;  // without the base instance (SPIRV-Cross adds it back)
  int32_t SPIRV_Cross_BaseInstance = 0;
  int32_t SPIRV_Cross_BaseVertex = 0;
  glm::vec4 gl_Position{0};
  float gl_PointSize = 1.0f;
};

struct FragmentInvocation {
  glm::vec4 gl_FragCoord{0};
  bool gl_FrontFacing = true;
  float gl_FragDepth = 0;
  bool gl_HelperInvocation = false;
  int32_t gl_PrimitiveID = 0;
  // A point's sprite coordinate (Vulkan spec, "Basic Point Rasterization"); set for points only.
  glm::vec2 gl_PointCoord{0.5f};
  // Set by `discard` in the entry point, which then returns (see Discard).
  bool gl_SquallDiscarded = false;
  // Derivatives across the invocation's 2x2 quad (fine: per row / per column of the quad).
  template <class T>
  static T dFdx(const T& v);
  template <class T>
  static T dFdy(const T& v);
  template <class T>
  static T fwidth(const T& v) {
    return glm::abs(dFdx(v)) + glm::abs(dFdy(v));
  }
  template <class T>
  static T dFdxFine(const T& v) { return dFdx(v); }
  template <class T>
  static T dFdyFine(const T& v) { return dFdy(v); }
  template <class T>
  static T dFdxCoarse(const T& v) { return dFdx(v); }
  template <class T>
  static T dFdyCoarse(const T& v) { return dFdy(v); }
};

// `discard`: ends the fragment invocation. In main it sets gl_SquallDiscarded and returns; in a
// function main calls it throws Discard, which the rasterizer catches (unwinding costs about a
// microsecond and a half a fragment: thrown from main, it was 70% of a pass that discards a
// quarter of its pixels).
struct Discard {};

struct GeometryInvocation {
  struct PerVertex {
    glm::vec4 gl_Position{0};
    float gl_PointSize = 1.0f;
  };
  std::array<PerVertex, 6> gl_in{};
  glm::vec4 gl_Position{0};
  float gl_PointSize = 1.0f;
  int32_t gl_PrimitiveIDIn = 0;
  int32_t gl_InvocationID = 0;
  static void EmitVertex() { detail::emitVertex(); }
  static void EndPrimitive() { detail::endPrimitive(); }
};

// ---------------------------------------------------------------------------------------------
// A translated shader, type-erased for the backend.
enum class Stage : uint8_t { Vertex, Geometry, Fragment, Compute };

namespace lanes {
template <int N>
struct FragmentBatch;  // lanes.h
}  // namespace lanes

// The lane-wide entry points of a module (the translator's lane emitter, translate/lanes.cpp;
// what they call: lanes.h), where it has them. compute<N>: runs invocations [first, first +
// count) (count <= N, local index order) of workgroup `group` (of `size` invocations) of a
// dispatch of `groups`.
struct LaneEntries {
  using Compute = void (*)(const Bindings& b, glm::uvec3 group, glm::uvec3 groups, glm::uvec3 size, uint32_t first,
                           uint32_t count);
  Compute compute8 = nullptr;
  Compute compute16 = nullptr;
  // fragment<N>: a batch of N / 4 2x2 quads of one primitive (lanes 4q..4q+3: quad q's
  // top-left, top-right, bottom-left, bottom-right pixel), their inputs, masks and outputs in
  // the batch (lanes.h FragmentBatch; raster/rasterization.cpp fills it and writes the samples).
  using Fragment8 = void (*)(const Bindings& b, lanes::FragmentBatch<8>& batch);
  using Fragment16 = void (*)(const Bindings& b, lanes::FragmentBatch<16>& batch);
  Fragment8 fragment8 = nullptr;
  Fragment16 fragment16 = nullptr;
};

struct ShaderModule {
  const char* name;
  uint64_t hash;  // FNV-1a 64 of the SPIR-V words, as computed by moduleHash()
  uint32_t wordCount;
  std::array<uint32_t, 3> workgroupSize;
  size_t sharedBytes;  // compute: the workgroup's shared variables
  bool usesBarrier;
  bool usesDerivatives;
  size_t invocationBytes;
  size_t invocationAlign;
  void (*construct)(void* at, const Bindings& b, void* shared);
  void (*destroy)(void* at);
  void (*main)(void* at);
  ComputeInvocation* (*compute)(void* at);
  VertexInvocation* (*vertex)(void* at);
  FragmentInvocation* (*fragment)(void* at);
  GeometryInvocation* (*geometry)(void* at);
  void* (*input)(void* at, uint32_t location);   // a user input's storage, by location
  void* (*output)(void* at, uint32_t location);  // a user output's storage, by location
  // Lane-wide entry points (null: the module runs scalar only), and why a module has none.
  const LaneEntries* lanes;
  const char* scalarReason;
};

template <class Base, class S>
Base* baseOf(void* at) {
  if constexpr (std::is_base_of_v<Base, S>)
    return static_cast<S*>(at);
  else
    return nullptr;
}

template <class S>
ShaderModule describe(const char* name, uint64_t hash, uint32_t words, uint32_t x, uint32_t y, uint32_t z,
                      size_t sharedBytes, bool barrier, bool derivatives, void* (*input)(void*, uint32_t),
                      void* (*output)(void*, uint32_t)) {
  return ShaderModule{
      name, hash, words, {x, y, z}, sharedBytes, barrier, derivatives, sizeof(S), alignof(S),
      [](void* at, const Bindings& b, void* shared) { new (at) S(b, shared); },
      [](void* at) { static_cast<S*>(at)->~S(); },
      [](void* at) { static_cast<S*>(at)->main(); },
      &baseOf<ComputeInvocation, S>, &baseOf<VertexInvocation, S>, &baseOf<FragmentInvocation, S>,
      &baseOf<GeometryInvocation, S>, input, output, nullptr, nullptr};
}

// describe()'s module with its lane-wide entry points (or the reason it has none).
inline ShaderModule withLanes(ShaderModule m, const LaneEntries* lanes, const char* scalarReason) {
  m.lanes = lanes;
  m.scalarReason = scalarReason;
  return m;
}

// Registers a module with the runtime (a static object of every translated shader).
struct Registration {
  explicit Registration(const ShaderModule& m);
};

// The hash translated modules are registered by.
uint64_t moduleHash(const uint32_t* words, size_t count);
// The native code of a SPIR-V module, or nullptr when none was compiled in.
const ShaderModule* findModule(const uint32_t* words, size_t count);

// ---------------------------------------------------------------------------------------------
// GLSL built-ins beyond GLM.
namespace glsl {
using namespace glm;

template <class T>
T atomicAdd(T& mem, T v) {
  // A helper invocation's atomic has no effect; what it returns is undefined (Vulkan spec,
  // "Helper Invocations"): here the current value.
  if (detail::helperInvocation()) return std::atomic_ref<T>(mem).load();
  return std::atomic_ref<T>(mem).fetch_add(v);
}
template <class T>
T atomicAnd(T& mem, T v) {
  if (detail::helperInvocation()) return std::atomic_ref<T>(mem).load();  // no effect
  return std::atomic_ref<T>(mem).fetch_and(v);
}
template <class T>
T atomicOr(T& mem, T v) {
  if (detail::helperInvocation()) return std::atomic_ref<T>(mem).load();  // no effect
  return std::atomic_ref<T>(mem).fetch_or(v);
}
template <class T>
T atomicXor(T& mem, T v) {
  if (detail::helperInvocation()) return std::atomic_ref<T>(mem).load();  // no effect
  return std::atomic_ref<T>(mem).fetch_xor(v);
}
template <class T>
T atomicExchange(T& mem, T v) {
  if (detail::helperInvocation()) return std::atomic_ref<T>(mem).load();  // no effect
  return std::atomic_ref<T>(mem).exchange(v);
}
template <class T>
T atomicMin(T& mem, T v) {
  std::atomic_ref<T> a(mem);
  T old = a.load();
  if (detail::helperInvocation()) return old;  // no effect (detail::helperInvocation)
  while (v < old && !a.compare_exchange_weak(old, v)) {
  }
  return old;
}
template <class T>
T atomicMax(T& mem, T v) {
  std::atomic_ref<T> a(mem);
  T old = a.load();
  if (detail::helperInvocation()) return old;  // no effect (detail::helperInvocation)
  while (v > old && !a.compare_exchange_weak(old, v)) {
  }
  return old;
}
// sin and cos inline, without a call into libm per component (a shader calls them per pixel:
// an SAO-style pass spends more time in libm's sinf than in its texture taps): fastmath.h's
// lane-wide sinCos at one lane, so that scalar and lane-wide invocations give the same bits
// (Cody-Waite reduction in double, Cephes' polynomials; absolute error below 2e-7, measured by
// the runtime's tests; Vulkan allows 2^-11). Arguments beyond 2^40 and NaN go to libm.
inline void sinCos(float x, float& s, float& c) { lanes::scalar::sinCos(x, s, c); }

inline float sin(float x) {
  float s, c;
  sinCos(x, s, c);
  return s;
}
inline float cos(float x) {
  float s, c;
  sinCos(x, s, c);
  return c;
}
template <length_t L, qualifier Q>
vec<L, float, Q> sin(const vec<L, float, Q>& v) {
  vec<L, float, Q> r;
  for (length_t i = 0; i < L; ++i) r[i] = sin(v[i]);
  return r;
}
template <length_t L, qualifier Q>
vec<L, float, Q> cos(const vec<L, float, Q>& v) {
  vec<L, float, Q> r;
  for (length_t i = 0; i < L; ++i) r[i] = cos(v[i]);
  return r;
}

// exp, exp2, log, log2, pow and atan (one and two arguments): fastmath.h's polynomials at one
// lane (errors against libm stated and tested there), so that a lane-wide invocation computes
// the bits a scalar one does. sqrt and inversesqrt stay GLM's (correctly rounded sqrt, and
// 1 / sqrt: the same bits as fastmath.h's).
#define SQUALL_GLSL_UNARY(name)                                         \
  inline float name(float x) { return lanes::scalar::name(x); }        \
  template <length_t L, qualifier Q>                                    \
  vec<L, float, Q> name(const vec<L, float, Q>& v) {                    \
    vec<L, float, Q> r;                                                 \
    for (length_t i = 0; i < L; ++i) r[i] = lanes::scalar::name(v[i]);  \
    return r;                                                           \
  }
SQUALL_GLSL_UNARY(exp)
SQUALL_GLSL_UNARY(exp2)
SQUALL_GLSL_UNARY(log)
SQUALL_GLSL_UNARY(log2)
SQUALL_GLSL_UNARY(atan)
#undef SQUALL_GLSL_UNARY
inline float pow(float x, float y) { return lanes::scalar::pow(x, y); }
template <length_t L, qualifier Q>
vec<L, float, Q> pow(const vec<L, float, Q>& x, const vec<L, float, Q>& y) {
  vec<L, float, Q> r;
  for (length_t i = 0; i < L; ++i) r[i] = lanes::scalar::pow(x[i], y[i]);
  return r;
}
inline float atan(float y, float x) { return lanes::scalar::atan2(y, x); }
template <length_t L, qualifier Q>
vec<L, float, Q> atan(const vec<L, float, Q>& y, const vec<L, float, Q>& x) {
  vec<L, float, Q> r;
  for (length_t i = 0; i < L; ++i) r[i] = lanes::scalar::atan2(y[i], x[i]);
  return r;
}

template <class T>
T atomicCompSwap(T& mem, T compare, T v) {
  if (detail::helperInvocation()) return std::atomic_ref<T>(mem).load();  // no effect
  std::atomic_ref<T>(mem).compare_exchange_strong(compare, v);
  return compare;
}

}  // namespace glsl

template <class T>
T FragmentInvocation::dFdx(const T& v) {
  T all[4];
  uint32_t lane = 0;
  detail::quadExchange(&v, all, sizeof(T), lane);
  return all[(lane & 2u) | 1u] - all[lane & 2u];
}
template <class T>
T FragmentInvocation::dFdy(const T& v) {
  T all[4];
  uint32_t lane = 0;
  detail::quadExchange(&v, all, sizeof(T), lane);
  return all[2u | (lane & 1u)] - all[lane & 1u];
}

}  // namespace squall::cpu

// Last: images.h builds on everything above (and includes this header itself, so that it can
// also be included alone).
#include <squall/cpu/images.h>
