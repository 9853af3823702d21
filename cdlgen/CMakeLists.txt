# cdlgen: the CDL front end (lexer, parser with library loading, lowering to the runtime's mission
# IR), the CDL writer, Graphviz export, policy graph -> mission generation (binding files), and
# mforge's own standard CDL library (lib/, embedded).
file(GLOB MFORGE_CDL_LIBRARY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*)
set(MFORGE_CDL_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_library.cpp)
add_custom_command(
  OUTPUT ${MFORGE_CDL_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${MFORGE_CDL_EMBEDDED} "-DFILES=${MFORGE_CDL_LIBRARY_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_library.cmake
  DEPENDS ${MFORGE_CDL_LIBRARY_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_library.cmake
  COMMENT "Embedding the CDL standard library"
  VERBATIM)

mforge_add_library(cdlgen
  SOURCES
    src/lexer.cpp
    src/symbols.cpp
    src/parser.cpp
    src/library.cpp
    src/lower.cpp
    src/frontend.cpp
    src/writer.cpp
    src/dot.cpp
    src/binding.cpp
    src/generate.cpp
    src/goal_mission.cpp
    ${MFORGE_CDL_EMBEDDED}
  PUBLIC_DEPS mforge::support mforge::runtime_ir mforge::pomdp
  PRIVATE_DEPS fmt::fmt)

file(GLOB MFORGE_CDLGEN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
if(MFORGE_CDLGEN_TESTS)
  mforge_add_test(cdlgen_tests SOURCES ${MFORGE_CDLGEN_TESTS} DEPS mforge::cdlgen)
endif()
