# The conformance library is part of every build (the CLI runs it: `squall conformance`);
# the test executables only with SQUALL_TESTS.

add_subdirectory(conformance)
if(SQUALL_TESTS)
  add_subdirectory(unit)
  add_subdirectory(techniques)
  add_subdirectory(frame)
  add_subdirectory(rain)
  add_subdirectory(toolchain)
  add_subdirectory(cli)
endif()
if(SQUALL_BENCH)
  add_subdirectory(bench)
endif()
