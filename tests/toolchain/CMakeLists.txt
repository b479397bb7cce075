# The shader toolchain's failures: a GLSL error fails the build naming file and line (also inside
# an #include), and a shader outside squall's subset fails it naming the shader.
function(squall_toolchain_test name shader expect)
  add_test(NAME toolchain.${name}
           COMMAND ${CMAKE_COMMAND} -DSQUALL_SOURCE_DIR=${CMAKE_SOURCE_DIR}
                   -DSQUALL_EMBED_TOOL=$<TARGET_FILE:squall_embed_shaders>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${name} -DSHADER=${shader} -DEXPECT=${expect}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run.cmake)
  set_tests_properties(toolchain.${name} PROPERTIES LABELS "unit;toolchain")
endfunction()
squall_toolchain_test(glsl_error_names_file_and_line syntax_error.frag "syntax_error.frag:4")
squall_toolchain_test(error_in_include_names_the_include include_error.frag "broken.glsl:3")
squall_toolchain_test(unsupported_construct_names_the_shader separate_sampler.frag
                      "shader 'separate_sampler.frag': separate texture/sampler")

# Layers the build holds: a technique source that includes the backend interface fails to build
# (layers.cmake), with squall_techniques' include directories as the main build has them.
set(backend_includes "$<TARGET_PROPERTY:squall_rhi_backend,INTERFACE_INCLUDE_DIRECTORIES>"
                     "$<TARGET_PROPERTY:squall_rhi,INTERFACE_INCLUDE_DIRECTORIES>")
add_test(NAME toolchain.technique_including_the_backend_interface_fails
         COMMAND ${CMAKE_COMMAND} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/layers -DCXX=${CMAKE_CXX_COMPILER}
                 "-DTECHNIQUE_INCLUDES=$<JOIN:$<TARGET_PROPERTY:squall_techniques,INCLUDE_DIRECTORIES>,|>"
                 "-DBACKEND_INCLUDES=$<JOIN:${backend_includes},|>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layers.cmake)
set_tests_properties(toolchain.technique_including_the_backend_interface_fails PROPERTIES LABELS "unit;toolchain")
