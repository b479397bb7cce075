# What every test executable shares: squall/test/device.h, the one way a test gets a device
# (validation on and required, messages checked when it goes away).
find_package(GTest REQUIRED)
add_library(squall_test_support INTERFACE)
target_include_directories(squall_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(squall_test_support INTERFACE squall::backends squall_conformance GTest::gtest)

# No test creates a device another way (a grep over the test sources, with the few exceptions
# named and explained in the script).
add_test(NAME tests.devices_come_from_the_support_header
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_devices.cmake)
set_tests_properties(tests.devices_come_from_the_support_header PROPERTIES LABELS unit)
