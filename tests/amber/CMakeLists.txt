# AmberScript tests (platforms/amber; `squall amber` in README.md):
#   amber.<backend>.<script>          the 20 third-party scripts of scripts/ (copied unchanged from
#                                     google/amber and VK-GL-CTS, MANIFEST.tsv), each on each
#                                     backend built in: labels "amber;<backend>"
#   amber.<backend>.own.<name>        squall's own scripts (own/) for commands the 20 do not use
#   amber.<backend>.control.<name>    negative controls (controls/: a script with one EXPECT
#                                     altered), which must fail with the line, the expected and
#                                     actual values and the largest difference: "amber;<backend>"
#   amber.malformed.<name>            squall's malformed-script corpus (malformed/): each must be
#                                     an error naming file and line, never a crash: "amber"
#   amber.layout, amber.scripts_unchanged   std140/std430 layout rules; the copies' sha256
#   amber.truncated_scripts           every script cut short at each line: an error at file:line
#   ctest --test-dir build -L amber --output-on-failure
find_package(GTest REQUIRED)
add_executable(squall_amber_tests amber_test.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
target_link_libraries(squall_amber_tests PRIVATE squall::amber squall_test_support GTest::gtest)
# The layout tests read the runner's internal layout rules (and AmberCpu its scripts' shaders).
target_include_directories(squall_amber_tests PRIVATE ${CMAKE_SOURCE_DIR}/platforms/amber/src)
if(SQUALL_CPU)
  target_link_libraries(squall_amber_tests PRIVATE squall::backend_cpu)  # precompileShaders
  target_compile_definitions(squall_amber_tests PRIVATE SQUALL_HAVE_CPU=1)
endif()

set(dir ${CMAKE_CURRENT_SOURCE_DIR})
set(skip_regex "\\[  SKIPPED \\]")
file(GLOB scripts RELATIVE ${dir}/scripts CONFIGURE_DEPENDS ${dir}/scripts/*.amber)
list(SORT scripts)
file(GLOB own_scripts RELATIVE ${dir}/own CONFIGURE_DEPENDS ${dir}/own/*.amber)
list(SORT own_scripts)

# Which skips a backend may report, and why (README.md, "squall amber", has the table):
#   opengl33: GL 3.3 has no compute shaders and no storage buffers;
#   cpu: none (a script's SPIR-V is translated and compiled at run time; the gaps below).
# vulkan and opengl must pass every script.
set(allow_skip_opengl33 "Capabilities::(compute|storageBuffers)")

# cpu: the scripts' shaders are compiled at run time (SPIR-V with no build-time translation),
# all at once by amber.cpu.precompile (one compiler run) into a cache folder in the build tree
# that every cpu amber test then loads them from (its fixture: it runs first).
set(amber_cpu_cache ${CMAKE_CURRENT_BINARY_DIR}/cpu-pipeline-cache)
if("cpu" IN_LIST SQUALL_CONFORMANCE_BACKENDS)
  add_test(NAME amber.cpu.precompile
           COMMAND squall_amber_tests --gtest_filter=AmberCpu.* --precompile ${dir}/scripts --precompile ${dir}/own
                   --pipeline-cache ${amber_cpu_cache})
  set_tests_properties(amber.cpu.precompile PROPERTIES LABELS "amber;cpu" FIXTURES_SETUP amber_cpu_cache)
endif()

# cpu: the translator's known gaps (SPIRV-Cross's C++ output that does not compile, found by
# these third-party scripts once their SPIR-V reached the translator at run time; two more,
# amber-compute_mat2x2's std140 mat2 * vec2 and gfz-struct-array-index's constant array of
# structs stored whole, are fixed, in the runtime's StridedMat and the translator): each such
# script is pinned to its compiler error ("name|regex"), so that a fix shows as a failing pin to
# turn into a passing script. And one script not run on cpu: gfz-two-loops-matrix writes
# matrix_u[4] of a vec4 (an out-of-range dynamic index: undefined in SPIR-V, but undefined
# behaviour in the translated C++, glm's operator[], which ASan reports and Debug asserts on).
set(cpu_translator_gaps
  "gfz-two-nested-for-loops-with-returns|shader 'variant_compute_shader': the C[+][+] compiler .* error: [^ ]*_29[^ ]* was not declared in this scope")
set(cpu_not_run gfz-two-loops-matrix)

foreach(backend IN LISTS SQUALL_CONFORMANCE_BACKENDS)
  set(allow "")
  if(DEFINED allow_skip_${backend})
    set(allow --allow-skip "${allow_skip_${backend}}")
  endif()
  set(fixture "")
  if(backend STREQUAL "cpu")
    list(APPEND allow --pipeline-cache ${amber_cpu_cache})
    set(fixture FIXTURES_REQUIRED amber_cpu_cache)
  endif()
  foreach(s IN LISTS scripts)
    get_filename_component(stem ${s} NAME_WE)
    if(backend STREQUAL "cpu" AND stem IN_LIST cpu_not_run)
      continue()
    endif()
    set(expect "")
    if(backend STREQUAL "cpu")
      foreach(g IN LISTS cpu_translator_gaps)
        string(FIND "${g}" "|" bar)
        string(SUBSTRING "${g}" 0 ${bar} gap)
        if(gap STREQUAL stem)
          math(EXPR from "${bar} + 1")
          string(SUBSTRING "${g}" ${from} -1 regex)
          set(expect --expect-error "${regex}")
        endif()
      endforeach()
    endif()
    add_test(NAME amber.${backend}.${stem}
             COMMAND squall_amber_tests --gtest_filter=Amber.Script --script ${dir}/scripts/${s} --backend ${backend} ${allow} ${expect})
    set_tests_properties(amber.${backend}.${stem} PROPERTIES LABELS "amber;${backend}"
                         SKIP_REGULAR_EXPRESSION "${skip_regex}" ${fixture})
  endforeach()
  # squall's own scripts (own/) for what the twenty do not use: EQ_BUFFER, RMSE_BUFFER,
  # EQ_HISTOGRAM_EMD_BUFFER, SERIES_FROM, FILL, LT/GE, DERIVE_PIPELINE.
  foreach(s IN LISTS own_scripts)
    get_filename_component(stem ${s} NAME_WE)
    add_test(NAME amber.${backend}.own.${stem}
             COMMAND squall_amber_tests --gtest_filter=Amber.Script --script ${dir}/own/${s} --backend ${backend} ${allow})
    set_tests_properties(amber.${backend}.own.${stem} PROPERTIES LABELS "amber;${backend}"
                         SKIP_REGULAR_EXPRESSION "${skip_regex}" ${fixture})
  endforeach()
endforeach()

# Negative controls: "name|regex" (no ';' in a regex: it would split the CMake argument).
set(controls
  "image_off_by_one|image_off_by_one\\.amber:37: EXPECT failed: EXPECT framebuffer IDX 0 0 SIZE 250 250 EQ_RGBA 255 0 0 254\n  pixel \\(0, 0\\) is \\(255, 0, 0, 255\\), expected \\(255, 0, 0, 254\\). 62500 of 62500 pixels differ. largest difference 1 \\(of 255\\)"
  "buffer_percent_tolerance|buffer_percent_tolerance\\.amber:76: EXPECT failed: .*\n  value 2 \\(byte 8\\) is 17, expected == 17\\.17989.*. 1 of 3 values fail. largest difference 0\\.1798"
  "buffer_float_eq|buffer_float_eq\\.amber:70: EXPECT failed: .*\n  value 1 \\(byte 12\\) is 6\\.09999.*, expected == 6\\.1001.*. 1 of 2 values fail. largest difference 0\\.0001"
  "depth_mapping|depth_mapping\\.amber:64: EXPECT failed: .*\n  value 0 \\(byte 0\\) is 0\\.6000000.*, expected == 0\\.3000000.*. largest difference 0\\.3000000"
  "gfz_compute_value|gfz_compute_value\\.amber:214: EXPECT failed: .*\n  value 0 \\(byte 0\\) is 42, expected == 41. 1 of 1 values fail. largest difference 1$"
  "gfz_image_colour|gfz_image_colour\\.amber:144: EXPECT failed: .*\n  pixel \\(0, 0\\) is \\(255, 0, 0, 255\\), expected \\(0, 255, 0, 255\\). 65536 of 65536 pixels differ. largest difference 255"
  "compare_buffers_rmse|compare_buffers_rmse\\.amber:9: EXPECT failed: EXPECT a RMSE_BUFFER b TOLERANCE 0\\.09\n  RMSE 0\\.09999993.*, expected at most 0\\.09. largest difference 0\\.1000000"
  "histogram_emd_differs|histogram_emd_differs\\.amber:39: EXPECT failed: .*\n  histogram EMD 0\\.249023438 \\(channel R\\), expected at most 0\\.001"
  "depth_compare_always|depth_compare_always\\.amber:53: EXPECT failed: EXPECT fb IDX 0 0 SIZE 48 64 EQ_RGBA 0 255 0 255\n  pixel \\(16, 0\\) is \\(255, 0, 0, 255\\), expected \\(0, 255, 0, 255\\). 2048 of 3072 pixels differ. largest difference 255"
  "repeat_four|repeat_four\\.amber:24: EXPECT failed: EXPECT counters IDX 0 EQ 5 10\n  value 0 \\(byte 0\\) is 4, expected == 5. 2 of 2 values fail. largest difference 2"
  "grid_cell|grid_cell\\.amber:55: EXPECT failed: .*\n  pixel \\(32, 0\\) is \\(255, 0, 0, 255\\), expected \\(0, 255, 255, 255\\). 1800 of 1800 pixels differ")
foreach(backend IN ITEMS vulkan opengl)
  if(NOT backend IN_LIST SQUALL_CONFORMANCE_BACKENDS)
    continue()
  endif()
  foreach(c IN LISTS controls)
    string(FIND "${c}" "|" bar)
    string(SUBSTRING "${c}" 0 ${bar} name)
    math(EXPR from "${bar} + 1")
    string(SUBSTRING "${c}" ${from} -1 regex)
    add_test(NAME amber.${backend}.control.${name}
             COMMAND squall_amber_tests --gtest_filter=Amber.Script --script ${dir}/controls/${name}.amber
                     --backend ${backend} --expect-failure "${regex}")
    set_tests_properties(amber.${backend}.control.${name} PROPERTIES LABELS "amber;${backend}")
  endforeach()
endforeach()

# The malformed corpus: "name|regex"; the errors a script shows only when it runs (the rhi's
# reflection of its pipeline) run on the first backend built in.
set(malformed
  "unknown_command|unknown_command\\.amber:5: unknown command 'DRAW_EVERYTHING'"
  "missing_end_shader|missing_end_shader\\.amber:4: SHADER 'frag' has no END \\(the file ends at line 8\\)"
  "missing_end_pipeline|missing_end_pipeline\\.amber:9: PIPELINE 'pipe' has no END"
  "bind_undeclared_buffer|bind_undeclared_buffer\\.amber:12: BIND: buffer 'missing_buf' is not a declared BUFFER or IMAGE"
  "expect_outside_buffer|expect_outside_buffer\\.amber:6: EXPECT: 2 values from byte 12 reach past the end of 'buf' \\(4 x uint32, 16 bytes\\)"
  "expect_outside_image|expect_outside_image\\.amber:17: EXPECT: the rectangle 30,30 size 4x4 is outside image 'fb' \\(32x32\\)"
  "expect_misaligned|expect_misaligned\\.amber:5: EXPECT: IDX 12 is not the offset of a value in 'buf'"
  "glsl_compile_error|glsl_compile_error\\.amber:3: SHADER 'frag' \\(GLSL\\) does not compile:\n.*glsl_compile_error\\.amber:8: ERROR: 'undeclared_value' : undeclared identifier"
  "spirv_asm_error|spirv_asm_error\\.amber:8: SHADER 'cs' \\(SPIRV-ASM\\) does not assemble: Invalid Opcode name 'OpFrobnicate'"
  "truncated_data|truncated_data\\.amber:4: BUFFER 'buf': DATA has no END \\(the file ends at line 6\\)"
  "truncated_command|truncated_command\\.amber:4: 'IDX' needs an index \\(the file ends here\\)"
  "empty|empty\\.amber:1: not an AmberScript file"
  "not_amberscript|not_amberscript\\.amber:1: not an AmberScript file"
  "bad_value|bad_value\\.amber:4: BUFFER 'buf': '70000' is not a uint16 value"
  "wrong_value_count|wrong_value_count\\.amber:3: BUFFER 'buf': 3 values are not a whole number of vec2<float>"
  "undeclared_pipeline|undeclared_pipeline\\.amber:3: pipeline 'no_such_pipeline' is not declared"
  "binding_type_mismatch|binding_type_mismatch\\.amber:12: BIND: the shaders declare \\(set 0, binding 0\\) 'B' as storage"
  "nothing_bound|nothing_bound\\.amber:9: PIPELINE 'pipe': the shaders declare \\(set 1, binding 2\\) 'B', but nothing is bound there")
# Those two need a backend that runs a script's shaders (the first of vulkan, opengl, opengl33 built in).
set(run_malformed binding_type_mismatch nothing_bound)
set(run_backend "")
foreach(b IN ITEMS vulkan opengl opengl33)
  if(b IN_LIST SQUALL_CONFORMANCE_BACKENDS AND NOT run_backend)
    set(run_backend ${b})
  endif()
endforeach()
foreach(m IN LISTS malformed)
  string(FIND "${m}" "|" bar)
  string(SUBSTRING "${m}" 0 ${bar} name)
  math(EXPR from "${bar} + 1")
  string(SUBSTRING "${m}" ${from} -1 regex)
  set(device "")
  if(name IN_LIST run_malformed)
    if(NOT run_backend)
      continue()
    endif()
    set(device --backend ${run_backend})
  endif()
  add_test(NAME amber.malformed.${name}
           COMMAND squall_amber_tests --gtest_filter=Amber.Script --script ${dir}/malformed/${name}.amber ${device}
                   --expect-error "${regex}")
  set_tests_properties(amber.malformed.${name} PROPERTIES LABELS "amber")
endforeach()
file(GLOB corpus RELATIVE ${dir}/malformed CONFIGURE_DEPENDS ${dir}/malformed/*.amber)
list(LENGTH corpus corpus_files)
list(LENGTH malformed corpus_tests)
if(NOT corpus_files EQUAL corpus_tests)
  message(FATAL_ERROR "tests/amber: ${corpus_files} files in malformed/ but ${corpus_tests} tests: give each file its expected error")
endif()

add_test(NAME amber.layout COMMAND squall_amber_tests --gtest_filter=AmberLayout.*)
set_tests_properties(amber.layout PROPERTIES LABELS "amber")
add_test(NAME amber.truncated_scripts COMMAND squall_amber_tests --gtest_filter=AmberRobustness.* --corpus ${dir}/scripts)
set_tests_properties(amber.truncated_scripts PROPERTIES LABELS "amber")
add_test(NAME amber.scripts_unchanged
         COMMAND ${CMAKE_COMMAND} -DDIR=${dir}/scripts -P ${dir}/check_manifest.cmake)
set_tests_properties(amber.scripts_unchanged PROPERTIES LABELS "amber")
