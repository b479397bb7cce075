# The embedding runtime every shader library links.
add_library(squall_shaders_runtime STATIC tools/find.cpp)
add_library(squall::shaders ALIAS squall_shaders_runtime)
target_include_directories(squall_shaders_runtime PUBLIC include)
target_link_libraries(squall_shaders_runtime PUBLIC squall::rhi)

# Build-time tool: reflects (through squall's reflection) and embeds SPIR-V modules.
add_executable(squall_embed_shaders tools/embed_shaders.cpp)
target_link_libraries(squall_embed_shaders PRIVATE squall::rhi)

# The technique modules' shaders: shaders/<module>/ for techniques/<module>/, and common/ for what
# the frame gives every module (the frame's uniforms, the full-screen triangle, the scene's depth).
# A shader's name is its path here ("lighting/lighting.frag"); #include "frame_common.glsl"
# finds common/.
file(GLOB_RECURSE SQUALL_PASS_SHADERS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.geom
     ${CMAKE_CURRENT_SOURCE_DIR}/*.frag ${CMAKE_CURRENT_SOURCE_DIR}/*.comp)
list(SORT SQUALL_PASS_SHADERS)
if(SQUALL_PASS_SHADERS)
  squall_add_shader_library(squall_pass_shaders SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
                            SOURCES ${SQUALL_PASS_SHADERS} INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/common)
endif()
