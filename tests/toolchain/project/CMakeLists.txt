# A tiny project that builds shaders with squall's toolchain; tests/toolchain/run.cmake builds it
# with one broken shader at a time and checks how the build fails.
cmake_minimum_required(VERSION 3.25)
project(squall_toolchain_probe LANGUAGES CXX)
include(${SQUALL_SOURCE_DIR}/cmake/SquallShaders.cmake)
add_executable(squall_embed_shaders IMPORTED)
set_target_properties(squall_embed_shaders PROPERTIES IMPORTED_LOCATION ${SQUALL_EMBED_TOOL})
add_library(squall::shaders INTERFACE IMPORTED)
squall_add_shader_library(probe_shaders SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR} SOURCES ${PROBE_SHADER})
