# Fails when a test creates a device other than through squall/test/device.h (validation on and
# required, messages checked when the device goes away). Run by CTest:
#   cmake -DROOT=<source dir> -P check_devices.cmake
# The exceptions, each with its reason:
set(allowed
  # the helper itself
  "tests/support/include/squall/test/device.h"
  # benchmarks time the backends without the validation layer, on purpose
  "tests/bench/"
  # the conformance runner reads the device's messages after every case itself
  # (backends/conformance/src/context.cpp) and reports them as the case's failure
  "tests/conformance/conformance_test.cpp"
)
# Lines that create no device: asking for an unknown backend must be an error.
set(allowed_lines [[createDevice\({\.backend = "metal"}\)]])

file(GLOB_RECURSE sources RELATIVE ${ROOT} ${ROOT}/tests/*.cpp ${ROOT}/tests/*.h ${ROOT}/backends/*/test/*.cpp)
set(found "")
foreach(f IN LISTS sources)
  set(skip FALSE)
  foreach(a IN LISTS allowed)
    string(FIND "${f}" "${a}" at)
    if(at EQUAL 0)
      set(skip TRUE)
    endif()
  endforeach()
  if(skip)
    continue()
  endif()
  file(STRINGS ${ROOT}/${f} lines REGEX "createDevice\\(")
  foreach(l IN LISTS lines)
    if(NOT l MATCHES "${allowed_lines}")
      string(STRIP "${l}" l)
      string(APPEND found "  ${f}: ${l}\n")
    endif()
  endforeach()
endforeach()
if(found)
  message(FATAL_ERROR "tests create devices without squall/test/device.h's validatedDevice():\n${found}")
endif()
message(STATUS "every test device comes from squall/test/device.h (${CMAKE_CURRENT_LIST_FILE})")
