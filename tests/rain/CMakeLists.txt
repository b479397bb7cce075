# The GPU rain simulation (techniques/rain/): terminal velocity, uniformity of the clusters,
# rain-map occlusion, depth-buffer collisions and bounces, and the hard cases, on every backend
# built in (labels "rain" and the backend's name; skipped where the device has no compute); and
# the statistics' own tests, on the host (rain.RainStatistics.*, label "rain").
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(squall_rain_tests rain_simulation_test.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
target_link_libraries(squall_rain_tests PRIVATE squall::techniques squall::backends squall_conformance squall_test_support
                      GTest::gtest_main)
set_property(DIRECTORY PROPERTY LABELS rain)
gtest_discover_tests(squall_rain_tests TEST_PREFIX "rain." TEST_FILTER "RainStatistics.*" DISCOVERY_TIMEOUT 60)
foreach(backend IN LISTS SQUALL_CONFORMANCE_BACKENDS)
  gtest_discover_tests(squall_rain_tests TEST_PREFIX "rain." TEST_FILTER "*/${backend}_*"
                       PROPERTIES LABELS ${backend} DISCOVERY_TIMEOUT 60)
endforeach()
