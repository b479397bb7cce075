# Frame-level tests: the default scene rendered through the pass graph at every tier on every
# backend built in (labels "frame" and the backend's name), each pair of backends compared with
# a stated tolerance, and the pass graph's scheduling and allocation on a real device.
find_package(GTest REQUIRED)
include(GoogleTest)
# tint_test.cpp is a technique module written by a test alone (docs/adding-a-technique.md), with
# its shader in a library of its own.
squall_add_shader_library(squall_tint_shaders SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders SOURCES tint.frag)
add_executable(squall_frame_tests frame_test.cpp frame_maths.cpp frame_graph_test.cpp rain_frame_test.cpp tint_test.cpp lighting_inputs_test.cpp
               ${SQUALL_TEST_SANITIZER_SOURCES})
target_link_libraries(squall_frame_tests PRIVATE squall::techniques squall::backends squall_conformance
                      squall_tint_shaders squall_test_support GTest::gtest_main)
target_compile_definitions(squall_frame_tests PRIVATE SQUALL_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/techniques/data"
                           SQUALL_FRAME_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
set_property(DIRECTORY PROPERTY LABELS frame)
foreach(backend IN LISTS SQUALL_CONFORMANCE_BACKENDS)
  gtest_discover_tests(squall_frame_tests TEST_PREFIX "frame." TEST_FILTER "*/${backend}_*"
                       PROPERTIES LABELS ${backend} DISCOVERY_TIMEOUT 60)
endforeach()
