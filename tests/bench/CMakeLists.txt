# Benchmarks: the rhi's own cost against raw Vulkan (same instance, device and SPIR-V).
if(NOT SQUALL_VULKAN)
  return()
endif()
find_package(benchmark REQUIRED)

squall_add_shader_library(squall_bench_shaders SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders
                          SOURCES tri.vert tri.frag touch.comp)

add_executable(squall_bench_rhi_overhead rhi_overhead_vulkan.cpp)
target_link_libraries(squall_bench_rhi_overhead PRIVATE squall::backends squall::backend_vulkan
                      squall_bench_shaders benchmark::benchmark)
# Designated initializers that leave members at their defaults are the rhi's style.
target_compile_options(squall_bench_rhi_overhead PRIVATE -Wno-missing-field-initializers)
