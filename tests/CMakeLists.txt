# The test executables (the conformance library they share with the CLI is in
# backends/conformance).
if(SQUALL_TESTS)
  add_subdirectory(conformance)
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
