# The AC4 technique layer: written once against rhi/ (it includes no backend header).
#   include/    the public API: the frame (Renderer), the pass graph, scenes, tiers, the sky,
#               and the module interface (technique.h)
#   frame/      the Renderer, the pass graph, the scene's upload, the list of built-in modules
#   scene/      scenes: the built-in town, glTF, scene files
#   tiers/      tier files: schema, resolution, formatting
#   sky/        the sun and sky at an hour (no pass of its own: the frame's uniforms)
#   <module>/   one technique each (shadow, gbuffer, lighting, rain, tonemap), its passes,
#               pipelines, resources and tier keys; <module>/include/ if it has a public API
# Sources are found by folder: every folder here but include/ is part of the library (a new
# module's folder needs no line here), and a folder's include/ is public.
find_package(glm REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(TinyGLTF REQUIRED)

file(GLOB SQUALL_TECHNIQUE_FOLDERS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(FILTER SQUALL_TECHNIQUE_FOLDERS EXCLUDE REGEX "^include$")
set(SQUALL_TECHNIQUE_SOURCES)
foreach(folder IN LISTS SQUALL_TECHNIQUE_FOLDERS)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${folder})
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
    list(APPEND SQUALL_TECHNIQUE_SOURCES ${sources})
  endif()
endforeach()
add_library(squall_techniques STATIC ${SQUALL_TECHNIQUE_SOURCES})
add_library(squall::techniques ALIAS squall_techniques)
target_include_directories(squall_techniques PUBLIC include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(folder IN LISTS SQUALL_TECHNIQUE_FOLDERS)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/include)
    target_include_directories(squall_techniques PUBLIC ${folder}/include)
  endif()
endforeach()
target_link_libraries(squall_techniques
  PUBLIC squall::rhi squall::shaders glm::glm
  PRIVATE tomlplusplus::tomlplusplus TinyGLTF::TinyGLTF)
if(TARGET squall_pass_shaders)
  target_link_libraries(squall_techniques PRIVATE squall_pass_shaders)
endif()
