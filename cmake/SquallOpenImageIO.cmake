# OpenImageIO, found once for the whole build (a global imported target): the conformance
# suite writes failure images with it, the CLI writes rendered frames.
find_package(OpenImageIO CONFIG REQUIRED)
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES IMPORTED_GLOBAL TRUE)
# Debian's OpenImageIO config names /usr/include/opencv4 (OpenCV is optional and usually not
# installed), which CMake rejects: keep only the include folders that exist.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    set(existing)
    foreach(dir IN LISTS dirs)
      if(EXISTS "${dir}")
        list(APPEND existing "${dir}")
      endif()
    endforeach()
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${existing}")
  endif()
endforeach()
