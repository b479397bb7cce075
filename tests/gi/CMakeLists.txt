# The GI module (techniques/gi): the bases' energy, placement, the probe file and its errors,
# shard merging (host, label "gi"); the bake against the closed form of a lit floor, probes inside
# geometry, the runtime against probe values the test writes (bilinear weights, missing probes,
# the hour blend across midnight, the height fade), and agreement with vulkan, on every backend
# built in (labels "gi" and the backend's name).
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(squall_gi_tests gi_test.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
target_link_libraries(squall_gi_tests PRIVATE squall::techniques squall::truth squall::backends squall_conformance squall_test_support
                      GTest::gtest_main)
set_property(DIRECTORY PROPERTY LABELS gi)
gtest_discover_tests(squall_gi_tests TEST_PREFIX "gi." TEST_FILTER "GiHost.*" DISCOVERY_TIMEOUT 60)
foreach(backend IN LISTS SQUALL_CONFORMANCE_BACKENDS)
  gtest_discover_tests(squall_gi_tests TEST_PREFIX "gi." TEST_FILTER "*/${backend}_*"
                       PROPERTIES LABELS ${backend} DISCOVERY_TIMEOUT 60)
endforeach()
# The sharded bake through the command line and mpirun (Debian's openmpi-bin).
add_test(NAME gi.sharded_bake_matches_one_process
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sharded_bake.sh $<TARGET_FILE:squall> ${CMAKE_CURRENT_SOURCE_DIR}/data/court.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/sharded_bake)
set_tests_properties(gi.sharded_bake_matches_one_process PROPERTIES LABELS "gi;vulkan" TIMEOUT 300)
# The per-pixel sweep of `squall report` (gi.basis: the report bakes each point's probes, renders,
# and compares indirect_diffuse with the Embree bounce at each pixel) on the court, then the
# JSON's structure (tests/cli/check_report.cmake).
if(SQUALL_VULKAN)
  add_test(NAME gi.report_basis_sweep
           COMMAND $<TARGET_FILE:squall> report --backend vulkan --sweep gi.basis --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/court.toml
                   --size 48x27 --frames 1 --out ${CMAKE_CURRENT_BINARY_DIR}/basis_report)
  add_test(NAME gi.report_basis_sweep_is_complete
           COMMAND ${CMAKE_COMMAND} -DREPORT=${CMAKE_CURRENT_BINARY_DIR}/basis_report/report.json
                   -P ${CMAKE_SOURCE_DIR}/tests/cli/check_report.cmake)
  set_tests_properties(gi.report_basis_sweep PROPERTIES FIXTURES_SETUP gi_basis_report LABELS "gi;vulkan;report" TIMEOUT 300)
  set_tests_properties(gi.report_basis_sweep_is_complete PROPERTIES FIXTURES_REQUIRED gi_basis_report LABELS "gi;vulkan;report")
  # The sky's light at the probes and the layers in height, each against its Embree reference.
  add_test(NAME gi.report_sky_and_layers_sweeps
           COMMAND $<TARGET_FILE:squall> report --backend vulkan --sweep gi.sky --sweep gi.layers
                   --scene ${CMAKE_CURRENT_SOURCE_DIR}/data/court.toml --size 48x27 --frames 1
                   --out ${CMAKE_CURRENT_BINARY_DIR}/sky_layers_report)
  add_test(NAME gi.report_sky_and_layers_beat_one_layer_and_the_dome
           COMMAND ${CMAKE_COMMAND} -DREPORT=${CMAKE_CURRENT_BINARY_DIR}/sky_layers_report/report.json
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_gi_report.cmake)
  set_tests_properties(gi.report_sky_and_layers_sweeps PROPERTIES FIXTURES_SETUP gi_sky_layers_report
                       LABELS "gi;vulkan;report" TIMEOUT 300)
  set_tests_properties(gi.report_sky_and_layers_beat_one_layer_and_the_dome PROPERTIES
                       FIXTURES_REQUIRED gi_sky_layers_report LABELS "gi;vulkan;report")
endif()
