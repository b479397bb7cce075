# cmake -DREPORT=<dir>/report.json -DCHECK=check_report.cmake -P check_report_negative.cmake
# The negative control of check_report.cmake: the same report with the ground truth's error made
# 0.01 must fail it, naming the ground truth.
cmake_minimum_required(VERSION 3.25)
file(READ "${REPORT}" json)
string(JSON n LENGTH "${json}" sweeps 0 points)
math(EXPR last "${n} - 1")
foreach(p RANGE ${last})
  string(JSON truth GET "${json}" sweeps 0 points ${p} truth)
  if(truth)
    string(JSON json SET "${json}" sweeps 0 points ${p} error mean "0.01")
  endif()
endforeach()
get_filename_component(dir "${REPORT}" DIRECTORY)
file(WRITE "${dir}/doctored.json" "${json}")
execute_process(COMMAND ${CMAKE_COMMAND} -DREPORT=${dir}/doctored.json -P ${CHECK} RESULT_VARIABLE rc
                OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(rc EQUAL 0 OR NOT out MATCHES "ground truth's error against itself is 0.01")
  message(FATAL_ERROR "check_report.cmake accepted a ground truth with an error of 0.01 (exit ${rc}):\n${out}")
endif()
message(STATUS "check_report.cmake rejects a ground truth with an error")
