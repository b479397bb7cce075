# cmake -DWORK=... -DCXX=... -DTECHNIQUE_INCLUDES=a|b -DBACKEND_INCLUDES=c|d -P layers.cmake
# The layer rule "techniques never include the backend interface", held by the build: a
# technique source including squall/rhi/driver.h must fail to compile, naming the header. Two
# controls make sure the failure is that rule and not a broken probe: the same source compiles
# with the backend interface's include directories, and a technique source including the rhi
# compiles with the techniques'.
file(REMOVE_RECURSE ${WORK})
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR}/layers -B ${WORK} -G Ninja -DCMAKE_CXX_COMPILER=${CXX}
          "-DTECHNIQUE_INCLUDES=${TECHNIQUE_INCLUDES}" "-DBACKEND_INCLUDES=${BACKEND_INCLUDES}"
  RESULT_VARIABLE configured OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT configured EQUAL 0)
  message(FATAL_ERROR "layer probe project did not configure:\n${out}")
endif()

function(probe target must_build)
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK} --target ${target}
                  RESULT_VARIABLE built OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(must_build AND NOT built EQUAL 0)
    message(FATAL_ERROR "${target} did not build (the probe is broken):\n${out}")
  elseif(NOT must_build)
    if(built EQUAL 0)
      message(FATAL_ERROR "${target} built: a technique source can include the backend interface")
    endif()
    string(FIND "${out}" "squall/rhi/driver.h" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "${target} failed, but not for want of squall/rhi/driver.h:\n${out}")
    endif()
  endif()
endfunction()
probe(technique_includes_rhi TRUE)
probe(backend_includes_backend TRUE)
probe(technique_includes_backend FALSE)
message(STATUS "a technique source including squall/rhi/driver.h fails to build, as it must")
