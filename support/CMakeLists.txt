mforge_add_library(support
  SOURCES src/error.cpp src/files.cpp src/graphviz.cpp src/json.cpp src/parallel.cpp
  PUBLIC_DEPS fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
mforge_add_test(support_tests SOURCES tests/expected_test.cpp tests/files_test.cpp tests/json_test.cpp tests/parallel_test.cpp DEPS mforge::support)
