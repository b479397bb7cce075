# A probe project for tests/toolchain/layers.cmake: each target compiles one source with the
# include directories one layer of the main build compiles with (passed in, '|'-separated).
cmake_minimum_required(VERSION 3.25)
project(squall_layer_probe LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
string(REPLACE "|" ";" technique_includes "${TECHNIQUE_INCLUDES}")
string(REPLACE "|" ";" backend_includes "${BACKEND_INCLUDES}")

# What a technique source sees: squall_techniques' include directories, those of what it links
# included.
add_library(technique_includes_rhi OBJECT includes_rhi.cpp)
target_include_directories(technique_includes_rhi PRIVATE ${technique_includes})
add_library(technique_includes_backend OBJECT includes_backend.cpp)
target_include_directories(technique_includes_backend PRIVATE ${technique_includes})
# What a backend sees: squall_rhi_backend's.
add_library(backend_includes_backend OBJECT includes_backend.cpp)
target_include_directories(backend_includes_backend PRIVATE ${backend_includes})
