# shapes_player: the instancing player (shapes/player.hpp): headless
# rendering through OSMesa, and a window through GLFW. It links libOSMesa and no other GL library
# (gl.hpp says why); GL entry points are loaded through the context.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
find_package(glm REQUIRED CONFIG)
find_package(glfw3 REQUIRED CONFIG)
add_library(shapes_player STATIC gl.cpp renderer.cpp offscreen.cpp window.cpp png.cpp)
target_include_directories(shapes_player PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shapes_player PUBLIC shapes_tess PRIVATE PkgConfig::OSMESA PNG::PNG glm::glm
  glfw)
