# emit: `mforge runtime emit` (docs/emit.md). Writes one robot of a mission as a self-contained C++17
# project: the runtime's sources and the templates in templates/ (embedded into the library at build
# time, as cdlgen embeds its CDL library), the mission compiled to constant tables, a Makefile and a
# CMakeLists.txt. Also the --record-io recorder of `mforge run` (the line-protocol streams).
#
# Every runtime header and source goes into the emitted project except compile.cpp: the robot gets
# the compiled tables, not the IR compiler.
file(GLOB MFORGE_EMIT_RUNTIME_FILES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/runtime/include/mforge/runtime/*.hpp ${PROJECT_SOURCE_DIR}/runtime/src/*.hpp
     ${PROJECT_SOURCE_DIR}/runtime/src/*.cpp)
list(FILTER MFORGE_EMIT_RUNTIME_FILES EXCLUDE REGEX "/src/compile\\.cpp$")
list(SORT MFORGE_EMIT_RUNTIME_FILES)
file(GLOB MFORGE_EMIT_TEMPLATES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/templates/*)
list(SORT MFORGE_EMIT_TEMPLATES)
set(MFORGE_EMIT_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp)
add_custom_command(
  OUTPUT ${MFORGE_EMIT_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${MFORGE_EMIT_EMBEDDED} -DROOT=${PROJECT_SOURCE_DIR}
          "-DFILES=${MFORGE_EMIT_RUNTIME_FILES}" -DTEMPLATE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/templates
          "-DTEMPLATES=${MFORGE_EMIT_TEMPLATES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${MFORGE_EMIT_RUNTIME_FILES} ${MFORGE_EMIT_TEMPLATES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the runtime sources and the emit templates"
  VERBATIM)

mforge_add_library(emit
  SOURCES src/emit.cpp src/tables.cpp src/record_io.cpp ${MFORGE_EMIT_EMBEDDED}
  PUBLIC_DEPS mforge::runtime mforge::sim mforge::support
  PRIVATE_DEPS fmt::fmt)

mforge_add_test(emit_unit_tests SOURCES tests/line_protocol_test.cpp tests/project_test.cpp
  DEPS mforge::emit)
