# cmake -DSQUALL=<squall> -DOUT=<dir> -P report_half_way.cmake
# A report that fails half way: the first backend measures, the cpu backend cannot start (a bad
# SQUALL_CPU_THREADS). The run exits non-zero, and report.json keeps the first backend's points
# with the cpu's failure recorded, naming its cause.
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE "${OUT}")
execute_process(COMMAND ${CMAKE_COMMAND} -E env SQUALL_CPU_THREADS=many ${SQUALL} report --backend ${FIRST} --backend cpu
                        --sweep lighting.resolution --size 32x18 --frames 1 --out ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(rc EQUAL 0)
  message(FATAL_ERROR "the run exited 0 although the cpu backend could not start:\n${out}")
endif()
file(READ "${OUT}/report.json" json)
string(JSON n LENGTH "${json}" sweeps 0 points)
math(EXPR last "${n} - 1")
set(measured 0)
set(failed 0)
foreach(p RANGE ${last})
  string(JSON backend GET "${json}" sweeps 0 points ${p} backend)
  string(JSON status GET "${json}" sweeps 0 points ${p} status)
  if(backend STREQUAL "${FIRST}" AND status STREQUAL "measured")
    math(EXPR measured "${measured} + 1")
  elseif(backend STREQUAL "cpu" AND status STREQUAL "failed")
    string(JSON reason GET "${json}" sweeps 0 points ${p} reason)
    if(NOT reason MATCHES "SQUALL_CPU_THREADS='many'")
      message(FATAL_ERROR "the cpu point's failure does not name its cause: ${reason}")
    endif()
    math(EXPR failed "${failed} + 1")
  endif()
endforeach()
if(NOT measured EQUAL 2 OR NOT failed EQUAL 2)
  message(FATAL_ERROR "expected ${FIRST}'s 2 points measured and cpu's 2 failed; found ${measured} and ${failed}:\n${json}")
endif()
message(STATUS "a failure half way is recorded, and what was measured before it is kept")
