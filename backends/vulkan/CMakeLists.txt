# The Vulkan backend: Vulkan 1.2+ with dynamic rendering, on an instance and a physical device
# from platforms/context/vulkan (headless).
find_package(Vulkan REQUIRED)

add_library(squall_backend_vulkan STATIC
  src/vulkan_driver.cpp
  src/vulkan_encoder.cpp
  src/vulkan_format.cpp
  src/vulkan_host_heap.cpp
  src/vulkan_instance.cpp
  src/vulkan_memory.cpp
  src/vulkan_pipeline.cpp
  src/vulkan_resources.cpp
)
add_library(squall::backend_vulkan ALIAS squall_backend_vulkan)
target_include_directories(squall_backend_vulkan PUBLIC include PRIVATE src)
# Public: vulkan_native.h (benchmarks only) exposes Vulkan handles. The instance and the
# physical device come from platforms/context/vulkan.
target_link_libraries(squall_backend_vulkan PUBLIC squall::rhi_backend Vulkan::Vulkan PRIVATE squall::platform_vulkan)

# The backend's own tests: its device-memory allocator (the placement arithmetic alone, on a
# fake heap, and a churn of resources on the device).
if(SQUALL_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(squall_vulkan_tests test/memory_test.cpp test/host_heap_test.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
  target_include_directories(squall_vulkan_tests PRIVATE src)
  target_link_libraries(squall_vulkan_tests PRIVATE squall_backend_vulkan squall::backends squall_test_support
                        GTest::gtest_main)
  # Labels as a directory property: gtest_discover_tests' PROPERTIES loses list values.
  set_property(DIRECTORY PROPERTY LABELS unit vulkan)
  gtest_discover_tests(squall_vulkan_tests TEST_PREFIX "vulkan-backend.")
endif()
