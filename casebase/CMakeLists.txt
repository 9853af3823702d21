# casebase: CBR case libraries on the tool side (docs/formats/cases.md): the in-memory CaseLibrary,
# our JSON format and MissionLab's .cases text format, the conversion to the runtime's plain
# CbrCase arrays (the robot never parses a file), and the trainer that learns a library from run logs
# (train.hpp, docs/casebase.md; it streams logs with sim::RunLogReader), and the tuner that optimises
# a library's outputs over simulated GoTo_CBR runs with NLopt and shrinks it (tune.hpp).
mforge_add_library(casebase
  SOURCES src/case_library.cpp src/cases_text.cpp src/cases_json.cpp src/train.cpp src/tune.cpp
  PUBLIC_DEPS mforge::support mforge::runtime
  PRIVATE_DEPS mforge::sim mforge::cdlgen nlohmann_json::nlohmann_json fmt::fmt NLopt::nlopt)

mforge_add_test(casebase_tests SOURCES tests/case_library_test.cpp tests/train_test.cpp tests/tune_test.cpp
  tests/obstacle_log_test.cpp
  DEPS mforge::casebase mforge::sim)
