# The Vulkan backend: Vulkan 1.2+ with dynamic rendering, on an instance and a physical device
# from platforms/context/vulkan (headless).
find_package(Vulkan REQUIRED)

add_library(squall_backend_vulkan STATIC
  src/vulkan_driver.cpp
  src/vulkan_encoder.cpp
  src/vulkan_format.cpp
  src/vulkan_instance.cpp
  src/vulkan_pipeline.cpp
  src/vulkan_resources.cpp
)
add_library(squall::backend_vulkan ALIAS squall_backend_vulkan)
target_include_directories(squall_backend_vulkan PUBLIC include PRIVATE src)
# Public: vulkan_native.h (benchmarks only) exposes Vulkan handles. The instance and the
# physical device come from platforms/context/vulkan.
target_link_libraries(squall_backend_vulkan PUBLIC squall::rhi_backend Vulkan::Vulkan PRIVATE squall::platform_vulkan)
