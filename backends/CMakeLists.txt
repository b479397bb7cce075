# The backend registry: the one place that lists the backends compiled in.
add_library(squall_backends STATIC registry.cpp)
add_library(squall::backends ALIAS squall_backends)
target_include_directories(squall_backends PUBLIC include)
# Its users get the rhi only: the backend interface (registry.cpp's) stays private.
target_link_libraries(squall_backends PUBLIC squall::rhi PRIVATE squall::rhi_backend)

if(SQUALL_VULKAN)
  add_subdirectory(vulkan)
  target_link_libraries(squall_backends PRIVATE squall::backend_vulkan)
  target_compile_definitions(squall_backends PRIVATE SQUALL_HAVE_VULKAN=1)
endif()

if(SQUALL_OPENGL)
  add_subdirectory(opengl)
  target_link_libraries(squall_backends PRIVATE squall::backend_opengl)
  target_compile_definitions(squall_backends PRIVATE SQUALL_HAVE_OPENGL=1)
endif()

if(SQUALL_CPU)
  add_subdirectory(cpu)
  target_link_libraries(squall_backends PRIVATE squall::backend_cpu)
  target_compile_definitions(squall_backends PRIVATE SQUALL_HAVE_CPU=1)
endif()

# The conformance suite every backend is held to, as a library (the CLI and tests/conformance).
add_subdirectory(conformance)
