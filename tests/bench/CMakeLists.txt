# Benchmarks: the rhi's own cost against raw API calls on the same device and SPIR-V, one
# executable per backend built (Vulkan: squall_bench_rhi_overhead, OpenGL: ..._gl), and the CPU
# backend against lavapipe (squall_bench_cpu_vs_lavapipe).
if(NOT SQUALL_VULKAN AND NOT SQUALL_OPENGL)
  return()
endif()
find_package(benchmark REQUIRED)

squall_add_shader_library(squall_bench_shaders SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders
                          SOURCES tri.vert tri.frag touch.comp fullscreen.vert sao.frag sao.comp small_tri.vert
                                  color.frag sprite.vert sprite.geom branchy.frag taps16.frag)

if(SQUALL_VULKAN)
  add_executable(squall_bench_rhi_overhead rhi_overhead_vulkan.cpp)
  # driverOf and the Vulkan handles behind the device: the backend interface, explicitly.
  target_link_libraries(squall_bench_rhi_overhead PRIVATE squall::backends squall::backend_vulkan squall::rhi_backend
                        squall_bench_shaders benchmark::benchmark)
  # Designated initializers that leave members at their defaults are the rhi's style.
  target_compile_options(squall_bench_rhi_overhead PRIVATE -Wno-missing-field-initializers)
endif()

if(SQUALL_OPENGL)
  add_executable(squall_bench_rhi_overhead_gl rhi_overhead_opengl.cpp)
  target_link_libraries(squall_bench_rhi_overhead_gl PRIVATE squall::backends squall::backend_opengl squall::rhi_backend
                        squall_bench_shaders benchmark::benchmark)
  target_compile_options(squall_bench_rhi_overhead_gl PRIVATE -Wno-missing-field-initializers)
endif()

# The CPU backend against lavapipe, the same workloads side by side (README "CPU backend").
if(SQUALL_CPU AND SQUALL_VULKAN)
  add_executable(squall_bench_cpu_vs_lavapipe cpu_vs_lavapipe.cpp)
  target_link_libraries(squall_bench_cpu_vs_lavapipe PRIVATE squall::backends squall_bench_shaders
                        benchmark::benchmark)
  target_compile_options(squall_bench_cpu_vs_lavapipe PRIVATE -Wno-missing-field-initializers)
endif()
