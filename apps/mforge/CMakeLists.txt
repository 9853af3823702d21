# The mforge front end: flag parsing, one call into a library per verb, artifacts, exit codes.
file(GLOB MFORGE_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mforge ${MFORGE_APP_SOURCES})
target_link_libraries(mforge PRIVATE mforge::pomdp mforge::cdlgen mforge::verify mforge::sim mforge::casebase mforge::emit mforge::rltrain mforge::plan mforge::support CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt)
# `mforge experiment` (experiment_commands.cpp).
target_link_libraries(mforge PRIVATE mforge::experiments)
# `experiment casebase` looks for its default input beside the source tree too.
target_compile_definitions(mforge PRIVATE MFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mforge_apply_common(mforge)
# The contract says build/mforge: put the binary at the top of the build tree.
set_target_properties(mforge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
