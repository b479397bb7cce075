# How devices come to exist on a system (headless first), and the `squall` command line.
add_subdirectory(gl)
find_package(CLI11 CONFIG REQUIRED)
add_executable(squall cli/main.cpp cli/devices.cpp cli/conformance_table.cpp ${SQUALL_TEST_SANITIZER_SOURCES})
target_link_libraries(squall PRIVATE squall::backends squall_conformance CLI11::CLI11)
