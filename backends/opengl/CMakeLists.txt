# The OpenGL backend: GL 4.5 core ("opengl") and a GL 3.3 core stand-in for lower-class
# platforms ("opengl33"), on headless contexts from platforms/context/gl. Shaders are
# SPIRV-Cross's GLSL of the same SPIR-V the other backends use, translated at run time.
find_package(spirv_cross_glsl REQUIRED CONFIG)

add_library(squall_backend_opengl STATIC
  src/gl_driver.cpp
  src/gl_encoder.cpp
  src/gl_format.cpp
  src/gl_loader.cpp
  src/gl_native.cpp
  src/gl_resources.cpp
  src/gl_shader.cpp
)
add_library(squall::backend_opengl ALIAS squall_backend_opengl)
target_include_directories(squall_backend_opengl PUBLIC include PRIVATE src)
target_link_libraries(squall_backend_opengl PUBLIC squall::rhi_backend
                      PRIVATE squall::platform_gl spirv-cross-glsl spirv-cross-core)

# The backend's own tests of its conventions (winding, origin, depth) on both entries.
if(SQUALL_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(squall_opengl_tests test/winding_test.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
  target_link_libraries(squall_opengl_tests PRIVATE squall::backends squall_conformance_shaders squall_test_support
                        GTest::gtest_main)
  # Labels as a directory property: gtest_discover_tests' PROPERTIES loses list values.
  set_property(DIRECTORY PROPERTY LABELS unit opengl opengl33)
  gtest_discover_tests(squall_opengl_tests TEST_PREFIX "opengl-backend.")
endif()
