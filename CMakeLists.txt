cmake_minimum_required(VERSION 3.25)
project(squall VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(SQUALL_VULKAN "Build the Vulkan backend" ON)
option(SQUALL_OPENGL "Build the OpenGL backend (GL 4.5 core and a GL 3.3 core stand-in)" ON)
option(SQUALL_CPU "Build the CPU-emulation backend (shaders translated to C++ at build time)" ON)
option(SQUALL_TESTS "Build the tests" ON)
option(SQUALL_BENCH "Build the benchmarks" ON)
option(SQUALL_WERROR "Treat warnings as errors" OFF)
set(SQUALL_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)
# squall's descriptors are meant to be filled partly ({.texture = t}: the rest keeps its
# default); GCC 12 warns about every designated initializer that omits a member.
add_compile_options(-Wno-missing-field-initializers)
if(SQUALL_WERROR)
  add_compile_options(-Werror)
endif()
if(SQUALL_SANITIZE)
  add_compile_options(-fsanitize=${SQUALL_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SQUALL_SANITIZE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SquallShaders)

find_package(SPIRV-Tools REQUIRED CONFIG)
find_package(spirv_cross_core REQUIRED CONFIG)

# Executables run under ASan in tests add these sources (see tests/keep_modules.cpp).
set(SQUALL_TEST_SANITIZER_SOURCES "")
if(SQUALL_SANITIZE MATCHES "address")
  set(SQUALL_TEST_SANITIZER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/tests/keep_modules.cpp)
endif()

if(SQUALL_TESTS)
  enable_testing()  # before the backends: their own tests register with CTest too
endif()

add_subdirectory(rhi)
add_subdirectory(shaders)
add_subdirectory(backends)
add_subdirectory(techniques)
add_subdirectory(tiers)
add_subdirectory(platforms)

# The backends compiled in: tests are instantiated and labelled per backend.
set(SQUALL_CONFORMANCE_BACKENDS "")
if(SQUALL_VULKAN)
  list(APPEND SQUALL_CONFORMANCE_BACKENDS vulkan)
endif()
if(SQUALL_OPENGL)
  list(APPEND SQUALL_CONFORMANCE_BACKENDS opengl opengl33)
endif()
if(SQUALL_CPU)
  list(APPEND SQUALL_CONFORMANCE_BACKENDS cpu)
endif()

add_subdirectory(tests)
