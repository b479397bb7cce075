find_package(GTest REQUIRED)
include(GoogleTest)

squall_add_shader_library(squall_unit_shaders SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders
  SOURCES reflect.comp interface.vert interface.frag mismatch.frag points.geom fill.comp points.vert)

# Tests of the rhi that need no device: reflection, validation, the hazard tracker.
add_executable(squall_unit_tests reflection_test.cpp hazards_test.cpp)
target_link_libraries(squall_unit_tests PRIVATE squall::rhi squall::rhi_backend squall_unit_shaders GTest::gtest_main)
target_include_directories(squall_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/rhi/src)
# Every test here is labelled "unit" (a directory property: gtest_discover_tests' PROPERTIES
# loses list values), and the device tests also their backend's name.
set_property(DIRECTORY PROPERTY LABELS unit)
gtest_discover_tests(squall_unit_tests TEST_PREFIX "unit.")

# Tests of the Device's validation and lifetimes, instantiated for every backend built in.

add_executable(squall_device_tests device_test.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
target_link_libraries(squall_device_tests PRIVATE squall::backends squall::rhi_backend squall_unit_shaders squall_conformance squall_test_support
                      GTest::gtest)
foreach(backend IN LISTS SQUALL_CONFORMANCE_BACKENDS)
  gtest_discover_tests(squall_device_tests TEST_PREFIX "device." TEST_FILTER "*/${backend}"
                       PROPERTIES LABELS ${backend})
endforeach()
# The tests of no one backend (the backend factory's own).
gtest_discover_tests(squall_device_tests TEST_PREFIX "device." TEST_FILTER "Backends.*" PROPERTIES LABELS unit)
