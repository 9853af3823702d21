# Cross-tool integration tests: run the built `mforge` binary as a user would.
mforge_add_test(cli_tests SOURCES cli_test.cpp sim_cli_test.cpp run_cli_test.cpp DEPS mforge::support nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(cli_tests PRIVATE MFORGE_EXE="$<TARGET_FILE:mforge>")
add_dependencies(cli_tests mforge)
