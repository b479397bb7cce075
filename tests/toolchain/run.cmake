# cmake -DSQUALL_SOURCE_DIR=... -DSQUALL_EMBED_TOOL=... -DWORK=... -DSHADER=... -DEXPECT=... -P run.cmake
# Builds tests/toolchain/project with SHADER; the build must fail and its output contain EXPECT.
file(REMOVE_RECURSE ${WORK})
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR}/project -B ${WORK} -G Ninja
          -DSQUALL_SOURCE_DIR=${SQUALL_SOURCE_DIR} -DSQUALL_EMBED_TOOL=${SQUALL_EMBED_TOOL}
          -DPROBE_SHADER=${SHADER}
  RESULT_VARIABLE configured OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT configured EQUAL 0)
  message(FATAL_ERROR "probe project did not configure:\n${out}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK} RESULT_VARIABLE built OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(built EQUAL 0)
  message(FATAL_ERROR "the build of ${SHADER} succeeded; it must fail")
endif()
string(FIND "${out}" "${EXPECT}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the failed build of ${SHADER} does not say '${EXPECT}':\n${out}")
endif()
message(STATUS "${SHADER}: build failed as expected, naming '${EXPECT}'")
