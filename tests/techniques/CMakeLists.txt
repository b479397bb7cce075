find_package(GTest REQUIRED)
include(GoogleTest)

# Tests of the technique layer that need no device (scenes, tiers, time of day, the pass
# graph's scheduling): every *_test.cpp here. Labelled "techniques".
file(GLOB SQUALL_TECHNIQUE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(SQUALL_TECHNIQUE_TESTS)
  add_executable(squall_technique_tests ${SQUALL_TECHNIQUE_TESTS})
  target_link_libraries(squall_technique_tests PRIVATE squall::techniques GTest::gtest_main)
  target_compile_definitions(squall_technique_tests PRIVATE
    SQUALL_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  set_property(DIRECTORY PROPERTY LABELS techniques)
  gtest_discover_tests(squall_technique_tests TEST_PREFIX "techniques.")
endif()
