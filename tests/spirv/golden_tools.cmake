# Every golden shader is checked by the real tools, one ctest each (label
# `tool`, run alone with `ctest -L tool`):
#   tests/out/glsl/<name>.vert|.frag -> tool.glslang.<name>.vert|.frag
#       glslangValidator -V <file> -o /dev/null            (stage from extension)
#   tests/out/hlsl/<name>.hlsl       -> tool.hlsl.<name>
#       glslangValidator -D -V -S vert -e main <file> -o /dev/null
#       (`-S frag` when the name ends in .frag.hlsl; fails on the tool's
#       "Entry point not found" warning too)
#   tests/out/spirv/<name>.spv       -> tool.spirv-val.<name>
#       spirv-val <file>
# The globs are re-run at build time (CONFIGURE_DEPENDS), so a golden added by
# `--update` gets its check without a manual re-configure. An empty folder, or
# none, simply adds no tests.
find_program(SHAPES_GLSLANG_VALIDATOR glslangValidator)
find_program(SHAPES_SPIRV_VAL spirv-val)
if(NOT SHAPES_GLSLANG_VALIDATOR)
  message(FATAL_ERROR "glslangValidator not found: every GLSL and HLSL golden is checked "
    "with it. Install it (Debian/Ubuntu: apt-get install glslang-tools) or pass "
    "-DSHAPES_GLSLANG_VALIDATOR=/path/to/glslangValidator.")
endif()
if(NOT SHAPES_SPIRV_VAL)
  message(FATAL_ERROR "spirv-val not found: every SPIR-V golden is checked with it. "
    "Install it (Debian/Ubuntu: apt-get install spirv-tools) or pass "
    "-DSHAPES_SPIRV_VAL=/path/to/spirv-val.")
endif()

set(SHAPES_GOLDEN_DIR ${PROJECT_SOURCE_DIR}/tests/out)

file(GLOB SHAPES_GOLDEN_GLSL CONFIGURE_DEPENDS
  ${SHAPES_GOLDEN_DIR}/glsl/*.vert ${SHAPES_GOLDEN_DIR}/glsl/*.frag)
foreach(file IN LISTS SHAPES_GOLDEN_GLSL)
  get_filename_component(name ${file} NAME) # keep .vert/.frag: both may exist
  add_test(NAME tool.glslang.${name}
    COMMAND ${SHAPES_GLSLANG_VALIDATOR} -V ${file} -o /dev/null)
  set_tests_properties(tool.glslang.${name} PROPERTIES LABELS tool)
endforeach()

file(GLOB SHAPES_GOLDEN_HLSL CONFIGURE_DEPENDS ${SHAPES_GOLDEN_DIR}/hlsl/*.hlsl)
foreach(file IN LISTS SHAPES_GOLDEN_HLSL)
  get_filename_component(name ${file} NAME_WLE)
  set(stage vert)
  if(name MATCHES "\\.frag$")
    set(stage frag)
  endif()
  add_test(NAME tool.hlsl.${name}
    COMMAND ${SHAPES_GLSLANG_VALIDATOR} -D -V -S ${stage} -e main ${file} -o /dev/null)
  # Without the entry function glslangValidator only warns and exits 0.
  set_tests_properties(tool.hlsl.${name} PROPERTIES LABELS tool
    FAIL_REGULAR_EXPRESSION "Entry point not found")
endforeach()

file(GLOB SHAPES_GOLDEN_SPIRV CONFIGURE_DEPENDS ${SHAPES_GOLDEN_DIR}/spirv/*.spv)
foreach(file IN LISTS SHAPES_GOLDEN_SPIRV)
  get_filename_component(name ${file} NAME_WLE)
  add_test(NAME tool.spirv-val.${name} COMMAND ${SHAPES_SPIRV_VAL} ${file})
  set_tests_properties(tool.spirv-val.${name} PROPERTIES LABELS tool)
endforeach()
