mforge_add_library(support
  SOURCES src/error.cpp src/files.cpp src/graphviz.cpp
  PUBLIC_DEPS fmt::fmt)
mforge_add_test(support_tests SOURCES tests/expected_test.cpp tests/files_test.cpp DEPS mforge::support)
