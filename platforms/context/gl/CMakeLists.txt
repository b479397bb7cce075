# Headless OpenGL contexts (OSMesa, EGL surfaceless / EGL device), the seam below
# backends/opengl (see include/squall/platforms/gl_context.h). The libraries are loaded with
# dlopen at run time so that binaries run (and report why) on machines without libOSMesa or libEGL.
add_library(squall_platform_gl STATIC src/gl_context.cpp src/osmesa_context.cpp src/egl_context.cpp)
add_library(squall::platform_gl ALIAS squall_platform_gl)
target_include_directories(squall_platform_gl PUBLIC include PRIVATE src)
target_link_libraries(squall_platform_gl PUBLIC squall::rhi PRIVATE ${CMAKE_DL_LIBS})
