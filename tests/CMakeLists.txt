# Cross-tool integration tests.
