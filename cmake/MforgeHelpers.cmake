# One helper to declare a library and one to declare its test binary, so every component is built
# with the same warnings and layout: <lib>/include/mforge/<lib>/*.hpp public, <lib>/src private,
# <lib>/tests GoogleTest suites.

set(MFORGE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
                    -Wcast-align -Woverloaded-virtual)

function(mforge_apply_common target)
  target_compile_options(${target} PRIVATE ${MFORGE_WARNINGS})
  if(MFORGE_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# mforge_add_library(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates target mforge_<NAME> with alias mforge::<NAME>.
function(mforge_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(mforge_${name} STATIC ${ARG_SOURCES})
  add_library(mforge::${name} ALIAS mforge_${name})
  target_include_directories(mforge_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(mforge_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  mforge_apply_common(mforge_${name})
endfunction()

# mforge_add_test(NAME SOURCES ... DEPS ...): one GoogleTest binary, registered test by test.
function(mforge_add_test name)
  if(NOT MFORGE_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  # tests/: the test-only helpers every suite may share (mutation.hpp, cli_support.hpp).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    MFORGE_SHARED_DIR="${MFORGE_SHARED_DIR}"
    MFORGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MFORGE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  mforge_apply_common(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
