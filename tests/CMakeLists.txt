# Cross-tool integration tests: run the built `mforge` binary as a user would.
mforge_add_test(cli_tests SOURCES cli_test.cpp sim_cli_test.cpp run_cli_test.cpp plan_cli_test.cpp DEPS mforge::support nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(cli_tests PRIVATE MFORGE_EXE="$<TARGET_FILE:mforge>")
add_dependencies(cli_tests mforge)
# Learning in `mforge run` (GoTo_LM, QLEARN, --qtable).
mforge_add_test(run_learning_tests SOURCES run_learning_test.cpp DEPS mforge::support nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(run_learning_tests PRIVATE MFORGE_EXE="$<TARGET_FILE:mforge>")
add_dependencies(run_learning_tests mforge)

# `mforge run` with the CBR selector (GoTo_CBR, --cases): the sample_cbr_behavioral_select demo.
mforge_add_test(run_cbr_tests SOURCES run_cbr_test.cpp DEPS mforge::support mforge::casebase nlohmann_json::nlohmann_json)
target_compile_definitions(run_cbr_tests PRIVATE MFORGE_EXE="$<TARGET_FILE:mforge>")
add_dependencies(run_cbr_tests mforge)

# `mforge casebase train | show | eval` on a logged run across a generated field.
mforge_add_test(casebase_cli_tests SOURCES casebase_cli_test.cpp DEPS mforge::support nlohmann_json::nlohmann_json)
target_compile_definitions(casebase_cli_tests PRIVATE MFORGE_EXE="$<TARGET_FILE:mforge>")
add_dependencies(casebase_cli_tests mforge)

# `mforge runtime emit` end to end: emit, record with `mforge run --record-io`, make, replay (and the
# aarch64 cross build under qemu-aarch64 when installed). Builds C++ with make: a test binary of its own.
mforge_add_test(emit_tests SOURCES emit_test.cpp DEPS mforge::support nlohmann_json::nlohmann_json)
target_compile_definitions(emit_tests PRIVATE MFORGE_EXE="$<TARGET_FILE:mforge>" MFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(emit_tests mforge)

# `mforge experiment` (issue 5): small configurations of pomdp-cost and lm through the CLI.
mforge_add_test(experiment_cli_tests SOURCES experiment_cli_test.cpp DEPS mforge::support nlohmann_json::nlohmann_json)
target_compile_definitions(experiment_cli_tests PRIVATE MFORGE_EXE="$<TARGET_FILE:mforge>")
add_dependencies(experiment_cli_tests mforge)

# The main job as an oracle: the room-clearing mission (POMDP -> policy graph -> cdlgen CDL) runs in
# worlds whose sound sources match the model's microphone, and reports as often as the model predicts.
mforge_add_test(room_clearing_tests SOURCES room_clearing_test.cpp DEPS mforge::cdlgen mforge::pomdp mforge::sim)

# Mutated inputs through the readers without a mutation test of their own (reader_mutation_test.cpp).
mforge_add_test(reader_mutation_tests SOURCES reader_mutation_test.cpp
                DEPS mforge::cdlgen mforge::pomdp mforge::rltrain mforge::sim mforge::support)
