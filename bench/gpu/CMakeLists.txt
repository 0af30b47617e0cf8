# egl_bench (bench/gpu/README.md): the player's Renderer on a GPU through
# EGL, headless; bench/gpu/run.sh builds and runs it. Built only where
# libEGL's development files are (Debian: libegl-dev); it links libEGL
# beside shapes_player's libOSMesa, but every GL call goes through the entry
# points loaded from the EGL context (runtime/player/gl.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(EGL IMPORTED_TARGET egl)
if(EGL_FOUND)
  add_executable(egl_bench egl_bench.cpp)
  target_link_libraries(egl_bench PRIVATE shapes_driver shapes_player PkgConfig::EGL)
else()
  message(STATUS "egl_bench not built: no libEGL development files (Debian: libegl-dev)")
endif()
