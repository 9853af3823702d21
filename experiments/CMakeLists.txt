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

# The intercept scenario's files (examples/intercept/), embedded for `mforge experiment qlearn`.
set(MFORGE_INTERCEPT_CPPS)
foreach(pair "intercept.ovl:interceptWorldText" "intercept_qlearn.cdl:interceptQlearnMissionText"
             "intercept_fsa.cdl:interceptFsaMissionText")
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 file)
  list(GET pair 1 fn)
  set(in ${PROJECT_SOURCE_DIR}/examples/intercept/${file})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${fn}.cpp)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${in} -DOUT=${out} -DNAME=${fn} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${in} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "Embedding examples/intercept/${file}"
    VERBATIM)
  list(APPEND MFORGE_INTERCEPT_CPPS ${out})
endforeach()

mforge_add_library(experiments
  SOURCES
    src/report.cpp
    src/svg_plot.cpp
    src/log_plot.cpp
    src/pomdp_cost.cpp
    src/lm.cpp
    src/qlearn.cpp
    src/cbr.cpp
    src/hospital.cpp
    ${MFORGE_INTERCEPT_CPPS}
    ${MFORGE_ROOM_CLEARING_CPP}
  PUBLIC_DEPS mforge::support mforge::pomdp mforge::sim mforge::casebase
  PRIVATE_DEPS mforge::cdlgen mforge::rltrain fmt::fmt NLopt::nlopt)

file(GLOB MFORGE_EXPERIMENTS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
mforge_add_test(experiments_tests SOURCES ${MFORGE_EXPERIMENTS_TESTS} DEPS mforge::experiments mforge::cdlgen)
