# The backend conformance suite as a library (see include/squall/conformance.h): what every
# backend must render, through the rhi's public API only, with the expected values from the maths
# of each case. Built in every configuration: the CLI's `squall conformance` links it, and so do
# the GoogleTest executables in tests/conformance (one CTest test per backend and case).
# Failure images are written with stb_image_write (PNG) and OpenEXR (src/image_file.cpp says why
# not OpenImageIO).
find_package(OpenEXR CONFIG REQUIRED)

squall_add_shader_library(squall_conformance_shaders
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders
  SOURCES
    pos_color.vert position.vert fullscreen.vert instanced.vert grid_quads.vert pulled_quads.vert
    points.vert mismatch.vert
    point_quads.geom strip_lines.geom sized_points.geom
    color.frag mrt.frag blend_source.frag sample_fullscreen.frag sample_depth.frag
    sample_depth_compare.frag sample_lod.frag sample_array.frag sample_3d.frag mismatch.frag discard.frag
    fragment_atomics.frag fragment_image_store.frag vertex_stores.vert sprite.vert sprite.frag
    storage_buffer.comp storage_image.comp atomic_append.comp write_indirect.comp
    indirect_groups.comp ubo_layout.comp ssbo_layout.comp push_constants.comp)

# The validation allow-list is embedded at build time; editing it reconfigures.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/validation-allowlist.txt SQUALL_ALLOWLIST_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/validation-allowlist.txt)
configure_file(src/allowlist_text.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/allowlist_text.cpp @ONLY)

add_library(squall_conformance STATIC
  src/agreement.cpp
  src/allowlist.cpp
  src/cases.cpp
  src/cases_clear.cpp
  src/cases_compute.cpp
  src/cases_copy.cpp
  src/cases_draw.cpp
  src/cases_errors.cpp
  src/cases_layout.cpp
  src/cases_raster.cpp
  src/cases_sampling.cpp
  src/cases_lines_points.cpp
  src/cases_stores.cpp
  src/context.cpp
  src/helpers.cpp
  src/image_compare.cpp
  src/image_file.cpp
  src/texels.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/allowlist_text.cpp)
add_library(squall::conformance ALIAS squall_conformance)
target_include_directories(squall_conformance PUBLIC include PRIVATE src)
target_link_libraries(squall_conformance
  PUBLIC squall::rhi
  PRIVATE squall_conformance_shaders squall::shaders OpenEXR::OpenEXR)
