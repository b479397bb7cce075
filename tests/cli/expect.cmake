# cmake -DCOMMAND="a;b;c" -DENV="K=V;..." -DRC=zero|nonzero|any -DEXPECT=regex [-DABSENT=file] -P expect.cmake
# Runs COMMAND with ENV and checks its exit status and that its output matches EXPECT; with
# ABSENT, that the file does not exist afterwards (a failed command leaves no partial output).
if(ABSENT)
  file(REMOVE "${ABSENT}")
endif()
set(cmd ${CMAKE_COMMAND} -E env ${ENV} ${COMMAND})
execute_process(COMMAND ${cmd} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(RC STREQUAL "zero" AND NOT rc EQUAL 0)
  message(FATAL_ERROR "exit status ${rc}, expected 0:\n${out}")
elseif(RC STREQUAL "nonzero" AND rc EQUAL 0)
  message(FATAL_ERROR "exit status 0, expected an error:\n${out}")
endif()
if(NOT out MATCHES "${EXPECT}")
  message(FATAL_ERROR "output does not match '${EXPECT}':\n${out}")
endif()
if(ABSENT AND EXISTS "${ABSENT}")
  message(FATAL_ERROR "${ABSENT} exists after the command:\n${out}")
endif()
