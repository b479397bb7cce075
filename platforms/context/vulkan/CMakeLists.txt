# The Vulkan instance, its debug messenger and the choice of the physical device, headless:
# the seam below backends/vulkan (see include/squall/platforms/vulkan_instance.h).
find_package(Vulkan REQUIRED)

add_library(squall_platform_vulkan STATIC
  src/headless_instance.cpp
  src/physical_device.cpp
  src/vulkan_instance.cpp
)
add_library(squall::platform_vulkan ALIAS squall_platform_vulkan)
target_include_directories(squall_platform_vulkan PUBLIC include PRIVATE src)
target_link_libraries(squall_platform_vulkan PUBLIC squall::rhi Vulkan::Vulkan)
