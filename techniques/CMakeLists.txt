# The AC4 technique layer: written once against rhi/ (it includes no backend header).
# The frame issue adds the first passes; until then this is an interface target.
add_library(squall_techniques INTERFACE)
add_library(squall::techniques ALIAS squall_techniques)
target_link_libraries(squall_techniques INTERFACE squall::rhi)
