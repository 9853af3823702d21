# sim: the simulator's worlds — the World IR, the MissionLab .ovl reader/writer, geometric queries
# for a disc robot, random obstacle fields, SVG drawings, and the `mforge run` loop (run.hpp, which
# steps mforge::runtime executors). CGAL is used by one translation unit
# only (src/geometry.cpp): its headers are heavy.
mforge_add_library(sim
  SOURCES
    src/world.cpp
    src/ovl_reader.cpp
    src/ovl_writer.cpp
    src/geometry.cpp
    src/field.cpp
    src/svg.cpp
    src/run.cpp
    src/run_log.cpp
    src/run_log_reader.cpp
  PUBLIC_DEPS mforge::support mforge::runtime
  PRIVATE_DEPS CGAL::CGAL fmt::fmt simdjson::simdjson)

file(GLOB MFORGE_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
if(MFORGE_SIM_TESTS)
  mforge_add_test(sim_tests SOURCES ${MFORGE_SIM_TESTS} DEPS mforge::sim fmt::fmt)
endif()
