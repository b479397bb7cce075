# The AC4 technique layer: written once against rhi/ (it includes no backend header). Scenes,
# tiers, time of day, the pass graph and the passes. Sources are found by folder: a file in
# src/ (or a folder below it) is part of the library.
find_package(glm REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(TinyGLTF REQUIRED)

file(GLOB_RECURSE SQUALL_TECHNIQUE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(squall_techniques STATIC ${SQUALL_TECHNIQUE_SOURCES})
add_library(squall::techniques ALIAS squall_techniques)
target_include_directories(squall_techniques PUBLIC include PRIVATE src)
target_link_libraries(squall_techniques
  PUBLIC squall::rhi glm::glm
  PRIVATE tomlplusplus::tomlplusplus TinyGLTF::TinyGLTF)
if(TARGET squall_pass_shaders)
  target_link_libraries(squall_techniques PRIVATE squall_pass_shaders)
endif()
