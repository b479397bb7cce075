# cmake -DCOMMAND="squall;render;...;--out" -DOUT=dir -DNAME=stem -DRUNS="ENV=V;ENV=W;..." -P same_frames.cmake
# Renders the frame once per environment setting of RUNS (COMMAND's last argument is --out, the
# file name is added per run) and fails unless every run's file is byte for byte the first's:
# for settings that must not change a bit (the CPU backend's lane width).
set(first "")
foreach(run ${RUNS})
  string(MAKE_C_IDENTIFIER "${run}" tag)
  set(file "${OUT}/${NAME}-${tag}.exr")
  file(REMOVE "${file}")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env ${run} ${COMMAND} ${file}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0 OR NOT EXISTS "${file}")
    message(FATAL_ERROR "${run}: exit status ${rc}:\n${out}")
  endif()
  if(first STREQUAL "")
    set(first "${file}")
    set(firstRun "${run}")
  else()
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${first}" "${file}" RESULT_VARIABLE same)
    if(NOT same EQUAL 0)
      message(FATAL_ERROR "the frame with ${run} (${file}) differs from the frame with ${firstRun} (${first})")
    endif()
  endif()
  message(STATUS "${run}: ${file}")
endforeach()
