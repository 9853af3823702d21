# pomdp/: models, readers/writers, the point-based solver, policy graphs and their evaluation.
file(GLOB MFORGE_POMDP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
mforge_add_library(pomdp
  SOURCES ${MFORGE_POMDP_SOURCES}
  PUBLIC_DEPS mforge::support Eigen3::Eigen
  PRIVATE_DEPS SuiteSparse::UMFPACK nlohmann_json::nlohmann_json fmt::fmt)

file(GLOB MFORGE_POMDP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
mforge_add_test(pomdp_tests SOURCES ${MFORGE_POMDP_TESTS} tests/tiny_models.cpp DEPS mforge::pomdp nlohmann_json::nlohmann_json)
