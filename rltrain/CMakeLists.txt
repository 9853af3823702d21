# rltrain/: explicit MDPs (read from Cassandra files without `observations:`), value iteration,
# policy iteration with exact sparse policy evaluation (UMFPACK), MDP policy files, and Q-learning of
# QLEARN tables from run logs and simulated episodes (mforge::sim, the runtime's update).
file(GLOB MFORGE_RLTRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
mforge_add_library(rltrain
  SOURCES ${MFORGE_RLTRAIN_SOURCES}
  PUBLIC_DEPS mforge::support mforge::pomdp mforge::sim mforge::runtime Eigen3::Eigen
  PRIVATE_DEPS SuiteSparse::UMFPACK nlohmann_json::nlohmann_json fmt::fmt)

file(GLOB MFORGE_RLTRAIN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
if(MFORGE_RLTRAIN_TESTS)
  mforge_add_test(rltrain_tests SOURCES ${MFORGE_RLTRAIN_TESTS} DEPS mforge::rltrain mforge::cdlgen nlohmann_json::nlohmann_json fmt::fmt)
endif()

# The `mforge rltrain` verbs, run through the built binary.
mforge_add_test(rltrain_cli_tests SOURCES tests/cli/rltrain_cli_test.cpp DEPS mforge::support nlohmann_json::nlohmann_json)
if(TARGET rltrain_cli_tests)
  target_compile_definitions(rltrain_cli_tests PRIVATE MFORGE_EXE="$<TARGET_FILE:mforge>")
  add_dependencies(rltrain_cli_tests mforge)
endif()
