# The CPU-emulation backend ("cpu"): the same SPIR-V as the other backends, translated at build
# time to C++ (tools/translate.cpp, on SPIRV-Cross's C++ backend) and compiled against squall's
# own runtime (runtime/), which the backend (src/) drives.
find_package(spirv_cross_glsl REQUIRED CONFIG)  # before cpp: its config names spirv-cross-glsl
find_package(spirv_cross_cpp REQUIRED CONFIG)

# Build-time translator: one SPIR-V module -> one C++ source (see cmake/SquallShaders.cmake).
add_executable(squall_cpu_translate tools/translate.cpp)
target_link_libraries(squall_cpu_translate PRIVATE spirv-cross-cpp spirv-cross-glsl spirv-cross-core)

# The runtime translated shaders call: resources, built-ins, textures, images, atomics,
# barriers and lockstep fibers, and the registry that maps SPIR-V to native code.
add_library(squall_cpu_runtime STATIC
  runtime/src/execution.cpp
  runtime/src/registry.cpp
  runtime/src/sampling.cpp
  runtime/src/texels.cpp)
add_library(squall::cpu_runtime ALIAS squall_cpu_runtime)
target_include_directories(squall_cpu_runtime PUBLIC runtime/include)
target_link_libraries(squall_cpu_runtime PUBLIC squall::rhi)

add_library(squall_backend_cpu STATIC
  src/cpu_driver.cpp
  src/cpu_encoder.cpp)
add_library(squall::backend_cpu ALIAS squall_backend_cpu)
target_include_directories(squall_backend_cpu PUBLIC include PRIVATE src)
target_link_libraries(squall_backend_cpu PUBLIC squall::rhi PRIVATE squall::cpu_runtime)
