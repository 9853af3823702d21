# experiments: the seed report's experiments reproduced in our tools (issue 5, docs/experiments.md).
# Each experiment is a function from a config struct to results, plus writers for its CSV, SVG and
# markdown table; `mforge experiment NAME` runs the full config, the tests small ones.
set(MFORGE_ROOM_CLEARING ${PROJECT_SOURCE_DIR}/examples/room_clearing/room_clearing.POMDP)
set(MFORGE_ROOM_CLEARING_CPP ${CMAKE_CURRENT_BINARY_DIR}/room_clearing_model.cpp)
add_custom_command(
  OUTPUT ${MFORGE_ROOM_CLEARING_CPP}
  COMMAND ${CMAKE_COMMAND} -DIN=${MFORGE_ROOM_CLEARING} -DOUT=${MFORGE_ROOM_CLEARING_CPP} -DNAME=roomClearingModelText
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${MFORGE_ROOM_CLEARING} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding the room-clearing POMDP"
  VERBATIM)

mforge_add_library(experiments
  SOURCES
    src/report.cpp
    src/svg_plot.cpp
    src/pomdp_cost.cpp
    src/lm.cpp
    ${MFORGE_ROOM_CLEARING_CPP}
  PUBLIC_DEPS mforge::support mforge::pomdp mforge::sim
  PRIVATE_DEPS mforge::cdlgen fmt::fmt)

file(GLOB MFORGE_EXPERIMENTS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
mforge_add_test(experiments_tests SOURCES ${MFORGE_EXPERIMENTS_TESTS} DEPS mforge::experiments mforge::cdlgen)
