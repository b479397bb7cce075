# The CPU-emulation backend ("cpu"): the same SPIR-V as the other backends, translated at build
# time to C++ (tools/translate.cpp, on SPIRV-Cross's C++ backend) and compiled against squall's
# own runtime (runtime/), which the backend (src/) drives.
find_package(spirv_cross_glsl REQUIRED CONFIG)  # before cpp: its config names spirv-cross-glsl
find_package(spirv_cross_cpp REQUIRED CONFIG)

# The translator, as a library: one SPIR-V module -> one C++ source (translate/translate.h).
add_library(squall_cpu_translator STATIC translate/translate.cpp)
add_library(squall::cpu_translator ALIAS squall_cpu_translator)
target_include_directories(squall_cpu_translator PUBLIC translate)
target_link_libraries(squall_cpu_translator PRIVATE spirv-cross-cpp spirv-cross-glsl spirv-cross-core)

# Build-time translator: a thin main over it (see cmake/SquallShaders.cmake).
add_executable(squall_cpu_translate tools/translate.cpp)
target_link_libraries(squall_cpu_translate PRIVATE squall_cpu_translator)

# The runtime translated shaders call: resources, built-ins, textures, images, atomics,
# barriers and lockstep fibers, and the registry that maps SPIR-V to native code.
add_library(squall_cpu_runtime STATIC
  runtime/src/execution.cpp
  runtime/src/registry.cpp
  runtime/src/sampling.cpp
  runtime/src/texels.cpp)
add_library(squall::cpu_runtime ALIAS squall_cpu_runtime)
target_include_directories(squall_cpu_runtime PUBLIC runtime/include)
target_link_libraries(squall_cpu_runtime PUBLIC squall::rhi)
# The backend's hot code (runtime, rasterizer, translated shaders): -O1 in Debug builds (the
# sanitizer builds run every test on it; -O1 keeps it debuggable), -O3 otherwise (GCC's SLP
# vectorizer turns GLM's vec4 loops into SSE).
set(SQUALL_CPU_OPT $<IF:$<CONFIG:Debug>,-O1,-O3> CACHE INTERNAL "")
target_compile_options(squall_cpu_runtime PRIVATE ${SQUALL_CPU_OPT})

add_library(squall_backend_cpu STATIC
  src/cpu_driver.cpp
  src/cpu_encoder.cpp
  src/raster/pipeline.cpp
  src/raster/draw.cpp
  src/raster/vertex_shading.cpp
  src/raster/geometry_shading.cpp
  src/raster/assembly.cpp
  src/raster/binning.cpp
  src/raster/rasterization.cpp
  src/raster/per_sample.cpp)
add_library(squall::backend_cpu ALIAS squall_backend_cpu)
target_include_directories(squall_backend_cpu PUBLIC include PRIVATE src)
target_link_libraries(squall_backend_cpu PUBLIC squall::rhi_backend PRIVATE squall::cpu_runtime)
target_compile_options(squall_backend_cpu PRIVATE ${SQUALL_CPU_OPT})

# The backend's own tests: determinism over thread counts, its checks, the translator's output.
if(SQUALL_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(squall_cpu_tests test/cpu_backend_test.cpp test/images_header_test.cpp test/fastmath_test.cpp
                 ${SQUALL_TEST_SANITIZER_SOURCES})
  target_link_libraries(squall_cpu_tests PRIVATE squall::backends squall::cpu_runtime squall::conformance squall_test_support
                        squall_conformance_shaders GTest::gtest_main)
  # 16-float lane vectors on a baseline x86-64 build: GCC's -Wpsabi notes that AVX-512 code
  # would pass them in registers; fastmath.h's functions are always inlined (no calls exist).
  set_source_files_properties(test/fastmath_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
  # Labels as a directory property: gtest_discover_tests' PROPERTIES loses list values.
  set_property(DIRECTORY PROPERTY LABELS unit cpu)
  gtest_discover_tests(squall_cpu_tests TEST_PREFIX "cpu-backend." DISCOVERY_TIMEOUT 60)
endif()
