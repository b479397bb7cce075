# squall_add_shader_library(<target> SOURCE_DIR <dir> SOURCES <files...> [INCLUDE_DIRS <dirs...>])
#
# For each GLSL source (GLSL 4.50, Vulkan dialect, #include allowed):
#   glslangValidator -> <name>.spv   (a compile error fails the build naming file and line)
#   spirv-val        -> validated    (SPIRV-Cross is never handed invalid SPIR-V)
# then squall_embed_shaders reflects every module with SPIRV-Cross (through squall's own
# reflection, so a shader outside the supported subset fails the build), writes a
# <name>.layout.txt beside each .spv, and embeds the words in a static library <target>
# whose table is squall::shaders::<target>() (see shaders/include/squall/shaders.h).
#
# With SQUALL_CPU, each validated module is also translated to C++ (squall_cpu_translate, on
# SPIRV-Cross's C++ backend; a construct the CPU runtime does not execute fails the build naming
# the shader) and compiled into <target>_cpu, linked whole into every user of <target>: each
# translation registers itself by the hash of its SPIR-V, so the CPU backend finds the native
# code of a module handed to Device::createShader.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val REQUIRED)

function(squall_add_shader_library target)
  cmake_parse_arguments(ARG "" "SOURCE_DIR" "SOURCES;INCLUDE_DIRS" ${ARGN})
  set(outdir ${CMAKE_CURRENT_BINARY_DIR}/${target})
  set(include_flags -I${CMAKE_SOURCE_DIR}/shaders/include)
  foreach(dir IN LISTS ARG_INCLUDE_DIRS)
    list(APPEND include_flags -I${dir})
  endforeach()
  set(spv_files)
  set(embed_args)
  set(cpp_files)
  foreach(src IN LISTS ARG_SOURCES)
    set(in ${ARG_SOURCE_DIR}/${src})
    set(out ${outdir}/${src}.spv)
    get_filename_component(out_dir ${out} DIRECTORY)
    add_custom_command(
      OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
      COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.2 ${include_flags}
              --depfile ${out}.d -o ${out} ${in}
      COMMAND ${SPIRV_VAL} --target-env vulkan1.2 ${out}
      DEPENDS ${in}
      DEPFILE ${out}.d
      COMMENT "glslang + spirv-val ${src}"
      VERBATIM)
    list(APPEND spv_files ${out})
    list(APPEND embed_args ${src}=${out})
    if(SQUALL_CPU)
      add_custom_command(
        OUTPUT ${out}.cpp
        COMMAND squall_cpu_translate ${out}.cpp ${src} ${out}
        DEPENDS squall_cpu_translate ${out}
        COMMENT "SPIR-V -> C++ (CPU backend) ${src}"
        VERBATIM)
      list(APPEND cpp_files ${out}.cpp)
    endif()
  endforeach()
  set(gen ${outdir}/${target}_embedded.cpp)
  add_custom_command(
    OUTPUT ${gen}
    COMMAND squall_embed_shaders ${gen} ${target} ${embed_args}
    DEPENDS squall_embed_shaders ${spv_files}
    COMMENT "reflect + embed shaders of ${target}"
    VERBATIM)
  add_library(${target} STATIC ${gen})
  target_link_libraries(${target} PUBLIC squall::shaders)
  if(SQUALL_CPU)
    add_library(${target}_cpu STATIC ${cpp_files})
    target_link_libraries(${target}_cpu PUBLIC squall::cpu_runtime)
    # Generated code: SPIRV-Cross declares what it may not use and names temporaries freely.
    target_compile_options(${target}_cpu PRIVATE -Wno-unused -Wno-unused-parameter -Wno-unused-but-set-variable
                           $<IF:$<CONFIG:Debug>,-O1,-O3>)  # as the CPU backend's runtime (backends/cpu)
    # The lane variants' 32- and 64-byte vectors (lanes.h) on a baseline x86-64 build: GCC's
    # -Wpsabi notes that AVX code would pass them differently, one per function, flooding the
    # build log; nothing crosses a compilation unit by value there (issue #18).
    target_compile_options(${target}_cpu PRIVATE -Wno-psabi)
    # Nothing names a translation: only its static registration keeps it, so link it whole.
    target_link_libraries(${target} PUBLIC "$<LINK_LIBRARY:WHOLE_ARCHIVE,${target}_cpu>")
  endif()
endfunction()
