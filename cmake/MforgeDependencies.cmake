# Finds every third-party dependency as an imported target. All come from Debian 12 packages
# (scripts/install-deps.sh). Components that do not use a dependency yet still resolve it here so a
# missing package is reported at configure time, not in a later issue.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)               # Eigen3::Eigen
find_package(SuiteSparse REQUIRED)                        # SuiteSparse::UMFPACK, SuiteSparse::CHOLMOD
find_package(NLopt REQUIRED)                              # NLopt::nlopt
find_package(CLI11 REQUIRED)                              # CLI11::CLI11
find_package(nlohmann_json 3.10 REQUIRED)                 # nlohmann_json::nlohmann_json
find_package(fmt REQUIRED)                                # fmt::fmt
find_package(simdjson REQUIRED)                           # simdjson::simdjson
find_package(Threads REQUIRED)

# CGAL 5.5 is header-only; silence its warning about the build type it prefers.
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL REQUIRED)                               # CGAL::CGAL

# OMPL 1.5's config only sets variables: wrap them in an imported target. It links Boost
# filesystem/serialization/system, whose -dev packages Debian does not pull in.
find_package(Boost REQUIRED COMPONENTS filesystem serialization system)
find_package(ompl REQUIRED)
if(NOT TARGET mforge::ompl)
  add_library(mforge::ompl INTERFACE IMPORTED GLOBAL)
  target_include_directories(mforge::ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(mforge::ompl INTERFACE ${OMPL_LIBRARIES}
                        Boost::filesystem Boost::serialization Boost::system)
endif()

if(MFORGE_BUILD_TESTS)
  find_package(GTest REQUIRED)                            # GTest::gtest, GTest::gtest_main
endif()
if(MFORGE_BUILD_BENCH)
  find_package(benchmark REQUIRED)                        # benchmark::benchmark
endif()
