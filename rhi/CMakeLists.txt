add_library(squall_rhi STATIC
  src/format.cpp
  src/reflection.cpp
  src/device.cpp
  src/command_list.cpp
  src/hazards.cpp
)
add_library(squall::rhi ALIAS squall_rhi)
target_include_directories(squall_rhi PUBLIC include PRIVATE src)
# Reflection and validation run on every module at run time (user SPIR-V included), before any
# backend sees it.
target_link_libraries(squall_rhi PRIVATE SPIRV-Tools-static spirv-cross-core)
