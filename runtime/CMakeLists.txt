# Header-only runtime pieces that generated code includes.
add_library(shapes_runtime INTERFACE)
target_include_directories(shapes_runtime INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_subdirectory(object)
if(NOT SHAPES_FRONT_ONLY)
  add_subdirectory(bake)
  add_subdirectory(tess)
  add_subdirectory(player)
endif()
