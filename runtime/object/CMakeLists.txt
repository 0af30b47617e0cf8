# shapes_object: the runtime object (.shobj) reader, writer and footprint
# report. runtime/CMakeLists.txt adds this folder.
add_library(shapes_object STATIC
  format.cpp
  validate.cpp
  reader.cpp
  writer.cpp
  footprint.cpp)
target_link_libraries(shapes_object PUBLIC shapes_runtime)

if(SHAPES_FUZZ)
  add_subdirectory(fuzz)
endif()
