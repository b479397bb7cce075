# The `squall` command line as a user meets it: what it prints and its exit status.
function(squall_cli_test name rc expect)
  cmake_parse_arguments(ARG "" "" "ARGS;ENV" ${ARGN})
  add_test(NAME cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:squall>;${ARG_ARGS}" "-DENV=${ARG_ENV}"
                   -DRC=${rc} "-DEXPECT=${expect}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS "cli")
endfunction()

squall_cli_test(unknown_backend nonzero "unknown backend 'metal'; built in: [a-z0-9, ]+"
                ARGS conformance --backend metal)
squall_cli_test(no_subcommand nonzero "A subcommand is required")
if(SQUALL_VULKAN)
  squall_cli_test(devices_lists_vulkan zero "vulkan:\n  available:   yes\n  device:"
                  ARGS devices)
  # No ICD: the loader finds no driver, and squall says so and what to do. (The exit status is
  # 0 when another backend is available.)
  squall_cli_test(devices_without_vulkan_driver any "available:   no: no Vulkan ICD found.*VK_ICD_FILENAMES"
                  ARGS devices ENV VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json)
  squall_cli_test(conformance_table zero "vulkan: [0-9]+ passed, 0 failed"
                  ARGS conformance --backend vulkan --case clear_)
endif()
if(SQUALL_OPENGL)
  squall_cli_test(devices_lists_gl_platforms zero "opengl \\(platform osmesa\\):\n  available:   yes.*opengl \\(platform egl\\):\n  available:   yes"
                  ARGS devices)
  squall_cli_test(conformance_on_egl zero "OpenGL 4.5 core \\(EGL [a-z]+\\)\\), validation on.*opengl: [0-9]+ passed, 0 failed"
                  ARGS conformance --backend opengl --platform egl --case clear_)
endif()
if(SQUALL_VULKAN)
  squall_cli_test(unknown_platform nonzero "backend 'vulkan' has no platform 'egl' \\(it has no choice of platform\\)"
                  ARGS conformance --backend vulkan --platform egl)
endif()
