# The compiler: front end -> IR -> backends -> driver. Sources are globbed per
# stage; a new file in a stage's folder joins that stage's library.
file(GLOB SHAPES_IR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ir/*.cpp)
add_library(shapes_ir STATIC ${SHAPES_IR_SOURCES})
target_include_directories(shapes_ir PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

file(GLOB SHAPES_FRONT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/front/*.cpp)
add_library(shapes_front STATIC ${SHAPES_FRONT_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/front/frontend.hpp)
target_link_libraries(shapes_front PUBLIC shapes_ir)
set_target_properties(shapes_front shapes_ir PROPERTIES LINKER_LANGUAGE CXX)
target_compile_definitions(shapes_front PUBLIC SHAPES_STDLIB_DIR="${PROJECT_SOURCE_DIR}/stdlib")

if(SHAPES_FUZZ)
  add_subdirectory(front/fuzz)
endif()
if(SHAPES_FRONT_ONLY)
  return()
endif()

find_package(glslang REQUIRED CONFIG)
find_package(SPIRV-Tools REQUIRED CONFIG)
find_package(SPIRV-Tools-opt REQUIRED CONFIG)
find_package(CLI11 QUIET CONFIG)

file(GLOB SHAPES_BACK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/back/*.cpp)
add_library(shapes_back STATIC ${SHAPES_BACK_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/ir/graph.hpp)
target_link_libraries(shapes_back PUBLIC shapes_ir)

file(GLOB SHAPES_SPIRV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/back/spirv/*.cpp)
add_library(shapes_spirv STATIC ${SHAPES_SPIRV_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/ir/graph.hpp)
target_include_directories(shapes_spirv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shapes_spirv PUBLIC glslang::glslang glslang::SPIRV
  glslang::glslang-default-resource-limits SPIRV-Tools-static SPIRV-Tools-opt Threads::Threads)
if(SHAPES_SANITIZE)
  # Debian's glslang is built without RTTI: UBSan's vptr check cannot link against it.
  target_compile_options(shapes_spirv PRIVATE -fno-sanitize=vptr)
endif()

file(GLOB SHAPES_DRIVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/driver/*.cpp)
list(FILTER SHAPES_DRIVER_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(shapes_driver STATIC ${SHAPES_DRIVER_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/ir/graph.hpp)
target_link_libraries(shapes_driver PUBLIC shapes_front shapes_back shapes_spirv shapes_player)
target_compile_definitions(shapes_driver PUBLIC SHAPES_VERSION="${PROJECT_VERSION}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/driver/main.cpp)
  add_executable(shapesc driver/main.cpp)
  target_link_libraries(shapesc PRIVATE shapes_driver)
endif()

# The driver's own settings: where `shapesc bake` finds the compiler and the
# bake libraries (compiler/driver/CMakeLists.txt).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/driver/CMakeLists.txt)
  add_subdirectory(driver)
endif()
