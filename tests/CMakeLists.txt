# The conformance library is part of every build (the CLI runs it: `squall conformance`);
# the test executables only with SQUALL_TESTS.

# Test executables of ASan builds add these sources (see keep_modules.cpp).
set(SQUALL_TEST_SANITIZER_SOURCES "")
if(SQUALL_SANITIZE MATCHES "address")
  set(SQUALL_TEST_SANITIZER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/keep_modules.cpp)
endif()

add_subdirectory(conformance)
if(SQUALL_TESTS)
  add_subdirectory(unit)
  add_subdirectory(toolchain)
  add_subdirectory(cli)
endif()
if(SQUALL_BENCH)
  add_subdirectory(bench)
endif()
