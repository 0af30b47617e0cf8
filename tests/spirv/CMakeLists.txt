# In-process SPIR-V compilation (shapes_spirv) against the real glslang and
# SPIRV-Tools, plus one real-tool check per golden shader (golden_tools.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/golden_tools.cmake)

# Debian's glslang is built without RTTI, so UBSan's vptr check in code that
# touches glslang classes cannot link (undefined typeinfo for TShader). Until
# compiler/CMakeLists.txt says this next to shapes_spirv, say it here.
if(SHAPES_SANITIZE)
  target_compile_options(shapes_spirv PRIVATE -fno-sanitize=vptr)
endif()

add_executable(spirv_test spirv_test.cpp)
target_link_libraries(spirv_test PRIVATE shapes_spirv GTest::gtest_main)
# The agreement test runs the tool on the same sources and compares words.
target_compile_definitions(spirv_test PRIVATE
  SHAPES_GLSLANG_VALIDATOR="${SHAPES_GLSLANG_VALIDATOR}")
gtest_discover_tests(spirv_test)
