add_library(squall_rhi STATIC
  src/format.cpp
  src/reflection.cpp
  src/device.cpp
  src/command_list.cpp
  src/hazards.cpp
  backend/src/backend_support.cpp
)
add_library(squall::rhi ALIAS squall_rhi)
# The rhi implements the backend interface's other side (it walks lists into Encoders, and
# keeps timings by backend_support.h's rule): it sees backend/include privately.
target_include_directories(squall_rhi PUBLIC include PRIVATE src backend/include)
# Reflection and validation run on every module at run time (user SPIR-V included), before any
# backend sees it.
target_link_libraries(squall_rhi PRIVATE SPIRV-Tools-static spirv-cross-core)

# The backend interface (driver.h, commands.inc) and what backends share (backend_support.h,
# compiled into squall_rhi): linked by the backends and by the tools and tests that reach a
# backend's driver (driverOf), never by squall_techniques, which sees only rhi/include
# (tests/toolchain/layers proves a technique including it fails to build).
add_library(squall_rhi_backend INTERFACE)
add_library(squall::rhi_backend ALIAS squall_rhi_backend)
target_include_directories(squall_rhi_backend INTERFACE backend/include)
target_link_libraries(squall_rhi_backend INTERFACE squall::rhi)
