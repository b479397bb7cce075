# How devices come to exist on a system (headless first), and the `squall` command line.
add_subdirectory(gl)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(squall cli/main.cpp cli/devices.cpp cli/conformance_table.cpp cli/render.cpp cli/tiers.cpp
               cli/bench.cpp cli/frame_io.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
target_link_libraries(squall PRIVATE squall::backends squall::techniques squall_conformance CLI11::CLI11
                      OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
