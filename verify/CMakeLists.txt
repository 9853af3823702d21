# verify: static checks of FSA missions (diagnostics with codes, fix-its; text, JSON, SARIF). The
# world checks use the simulator's .ovl reader and geometry (mforge::sim), so both tools read a world
# the same way.
mforge_add_library(verify
  SOURCES
    src/diagnostic.cpp
    src/catalog.cpp
    src/checks.cpp
    src/fix.cpp
    src/frontend.cpp
  PUBLIC_DEPS mforge::cdlgen mforge::runtime_ir mforge::sim mforge::support nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt)

file(GLOB MFORGE_VERIFY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
if(MFORGE_VERIFY_TESTS)
  mforge_add_test(verify_tests SOURCES ${MFORGE_VERIFY_TESTS} DEPS mforge::verify nlohmann_json::nlohmann_json fmt::fmt)
  if(TARGET verify_tests)
    # The 1000-state mission generator is shared with bench/verify_bench.cpp.
    target_include_directories(verify_tests PRIVATE ${PROJECT_SOURCE_DIR}/bench)
  endif()
endif()
