# The conformance tests (built with SQUALL_TESTS): squall_conformance_tests runs every case of
# the conformance library (backends/conformance) on every backend named in
# SQUALL_CONFORMANCE_BACKENDS, one CTest test per (backend, case), named "<backend>.<case>" and labelled "conformance;<backend>":
#   ctest --test-dir build -L conformance --output-on-failure
# and, when vulkan is among them, one per (other backend, case) comparing that backend's outputs
# with vulkan's, named "agreement.<backend>.<case>" and labelled "agreement;<backend>":
#   ctest --test-dir build -L agreement --output-on-failure
# Failure images go to $SQUALL_TEST_OUTPUT, or conformance-output/ in the test's working
# directory (build/tests/conformance).
find_package(OpenEXR CONFIG REQUIRED)  # the self-tests read back the EXR files the library writes
find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(squall_conformance_tests conformance_test.cpp selftest.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
# The self-tests check the library's encodings and image files through its public headers.
target_link_libraries(squall_conformance_tests PRIVATE squall::conformance squall::backends OpenEXR::OpenEXR GTest::gtest)

# SQUALL_CONFORMANCE_BACKENDS (top-level CMakeLists.txt) lists the backends built in.
# Labels: "conformance;<backend>" for the cases, "conformance" for the self-tests,
# "agreement;<backend>" for the agreement tests. A list value does not survive
# gtest_discover_tests' PROPERTIES, so each call names its tests' list (TEST_LIST) and a CTest
# script included after the discovered tests (conformance_labels.cmake) labels each list.
set(labels_script "")
macro(squall_label_discovered list labels)
  string(APPEND labels_script
    "if(${list})\n  set_tests_properties(\${${list}} PROPERTIES LABELS \"${labels}\")\n"
    "elseif(NOT DEFINED ${list})  # not built yet: gtest_discover_tests added a NOT_BUILT test\n"
    "  set_tests_properties(squall_conformance_tests_NOT_BUILT PROPERTIES LABELS \"${labels}\")\n"
    "endif()\n")
endmacro()
# The suite's own maths (encodings, allow-list), no device needed.
gtest_discover_tests(squall_conformance_tests TEST_FILTER "conformance_selftest.*"
  TEST_LIST squall_conformance_selftest_tests DISCOVERY_TIMEOUT 60)
squall_label_discovered(squall_conformance_selftest_tests "conformance")
foreach(backend IN LISTS SQUALL_CONFORMANCE_BACKENDS)
  # gtest_discover_tests marks "[  SKIPPED ]" output as skipped (SKIP_REGULAR_EXPRESSION).
  gtest_discover_tests(squall_conformance_tests
    TEST_FILTER "${backend}.*"
    TEST_LIST squall_conformance_${backend}_tests
    DISCOVERY_TIMEOUT 60)
  squall_label_discovered(squall_conformance_${backend}_tests "conformance;${backend}")
  # The GL backends once more on the other headless context platform (OSMesa is the
  # default; EGL is how GPU drivers and Mesa >= 25.1 run headless): "egl.<backend>.<case>".
  if(backend MATCHES "^opengl")
    gtest_discover_tests(squall_conformance_tests
      TEST_FILTER "${backend}.*"
      TEST_PREFIX "egl."
      TEST_LIST squall_conformance_egl_${backend}_tests
      PROPERTIES ENVIRONMENT SQUALL_GL_PLATFORM=egl
      DISCOVERY_TIMEOUT 60)
    squall_label_discovered(squall_conformance_egl_${backend}_tests "conformance;${backend};egl")
  endif()
endforeach()
# Agreement: every case on each other backend against vulkan ("agreement.<backend>.<case>").
if(vulkan IN_LIST SQUALL_CONFORMANCE_BACKENDS)
  foreach(backend IN LISTS SQUALL_CONFORMANCE_BACKENDS)
    if(NOT backend STREQUAL "vulkan")
      gtest_discover_tests(squall_conformance_tests
        TEST_FILTER "agreement.${backend}.*"
        TEST_LIST squall_agreement_${backend}_tests
        DISCOVERY_TIMEOUT 60)
      squall_label_discovered(squall_agreement_${backend}_tests "agreement;${backend}")
    endif()
  endforeach()
endif()
# After gtest_discover_tests' own include files (TEST_INCLUDE_FILES are read in order).
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/conformance_labels.cmake CONTENT "${labels_script}")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/conformance_labels.cmake)
