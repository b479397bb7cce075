# The fog module (techniques/fog/): the integration, the lighting model of the medium, energy,
# the closed form of height fog, the temporal history and its hard cases, a host ray-marched
# reference, scheduling, and agreement with vulkan, on every backend built in (labels "fog" and
# the backend's name); the phase function's normalization on the host (fog.FogPhase.*).
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(squall_fog_tests fog_test.cpp ${CMAKE_SOURCE_DIR}/tests/frame/frame_maths.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
target_include_directories(squall_fog_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/frame)
target_link_libraries(squall_fog_tests PRIVATE squall::techniques squall::backends squall_conformance squall_test_support
                      GTest::gtest_main)
target_compile_definitions(squall_fog_tests PRIVATE SQUALL_SCENES_DIR="${CMAKE_SOURCE_DIR}/docs/scenes")
set_property(DIRECTORY PROPERTY LABELS fog)
gtest_discover_tests(squall_fog_tests TEST_PREFIX "fog." TEST_FILTER "FogPhase.*" DISCOVERY_TIMEOUT 60)
foreach(backend IN LISTS SQUALL_CONFORMANCE_BACKENDS)
  gtest_discover_tests(squall_fog_tests TEST_PREFIX "fog." TEST_FILTER "*/${backend}_*"
                       PROPERTIES LABELS ${backend} DISCOVERY_TIMEOUT 60)
endforeach()
