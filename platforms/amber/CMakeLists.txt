# squall_amber: the AmberScript runner (include/squall/amber.h), used by `squall amber`
# (platforms/cli) and by the tests in tests/amber. It runs scripts through the rhi only.
# GLSL in scripts is compiled at run time with glslang's library (the glslang-dev package
# squall's build already needs for glslangValidator); SPIR-V assembly with SPIRV-Tools.
find_package(Threads REQUIRED)  # glslang-config.cmake (Debian 12) names Threads::Threads without finding it
find_package(glslang CONFIG REQUIRED)
add_library(squall_amber STATIC src/parser.cpp src/layout.cpp src/shaders.cpp src/runner.cpp)
add_library(squall::amber ALIAS squall_amber)
target_include_directories(squall_amber PUBLIC include PRIVATE src)
target_link_libraries(squall_amber
  PUBLIC squall::rhi
  PRIVATE squall::conformance glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
          SPIRV-Tools-static)
# Debian's glslang is built without RTTI: UBSan's vptr check would need typeinfo of its classes
# (TShader, TProgram), which the library does not have.
if(SQUALL_SANITIZE MATCHES "undefined")
  set_source_files_properties(src/shaders.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
