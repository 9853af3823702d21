# The robot runtime (a separate product: C++17, no dependencies). For now it holds the mission IR,
# header-only, shared with the tools that produce and check missions.
add_library(mforge_runtime_ir INTERFACE)
add_library(mforge::runtime_ir ALIAS mforge_runtime_ir)
target_include_directories(mforge_runtime_ir INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(mforge_runtime_ir INTERFACE cxx_std_17)

# Keeps the IR honest: compile it the way the runtime will be compiled.
add_library(mforge_runtime_ir_check OBJECT tests/mission_ir_check.cpp)
target_link_libraries(mforge_runtime_ir_check PRIVATE mforge::runtime_ir)
set_target_properties(mforge_runtime_ir_check PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_compile_options(mforge_runtime_ir_check PRIVATE -fno-exceptions -fno-rtti)
mforge_apply_common(mforge_runtime_ir_check)
