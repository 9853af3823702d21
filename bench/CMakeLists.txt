# Benchmarks and the scripts that regenerate docs/benchmarks/.

# Benchmark models built in code (RockSample); header-and-source pairs live directly in bench/.
add_library(mforge_bench_models STATIC rocksample.cpp)
add_library(mforge::bench_models ALIAS mforge_bench_models)
target_include_directories(mforge_bench_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mforge_bench_models PUBLIC mforge::pomdp PRIVATE fmt::fmt)
mforge_apply_common(mforge_bench_models)

# rocksample_gen N K -o FILE.POMDP
add_executable(rocksample_gen rocksample_gen.cpp)
target_link_libraries(rocksample_gen PRIVATE mforge_bench_models mforge::pomdp mforge::support CLI11::CLI11)
mforge_apply_common(rocksample_gen)

mforge_add_test(bench_tests SOURCES tests/rocksample_test.cpp DEPS mforge_bench_models)

# verify_bench: mforge verify on a generated 1000-state mission (docs/benchmarks/verify.md).
add_executable(verify_bench verify_bench.cpp)
target_include_directories(verify_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(verify_bench PRIVATE mforge::verify mforge::cdlgen fmt::fmt benchmark::benchmark)
mforge_apply_common(verify_bench)

# pomdp_bench: Google Benchmark kernels of the solver (belief update, solve with a backup budget,
# exact evaluation) on RockSample and a tiger model built in code.
add_executable(pomdp_bench pomdp_bench.cpp)
target_link_libraries(pomdp_bench PRIVATE mforge_bench_models mforge::pomdp benchmark::benchmark)
mforge_apply_common(pomdp_bench)

# runlog_bench: generates a ~1 GiB run log in /tmp and streams it with sim::RunLogReader; reports
# records/s and peak RSS (docs/benchmarks/runlog.md).
add_executable(runlog_bench runlog_bench.cpp)
target_link_libraries(runlog_bench PRIVATE mforge::sim CLI11::CLI11)
mforge_apply_common(runlog_bench)

# runtime_bench: Executor::step for a 10-state mission with 100 obstacles in view, and the line
# protocol's frame formatting/parsing (docs/benchmarks/runtime.md; bench/runtime_table.sh).
add_executable(runtime_bench runtime_bench.cpp)
target_link_libraries(runtime_bench PRIVATE mforge::runtime mforge::cdlgen fmt::fmt benchmark::benchmark)
mforge_apply_common(runtime_bench)

# sensing_bench: the simulator's obstacle sensing and collision test, scanning every obstacle and with
# the run's ObstacleIndex (docs/benchmarks/sensing.md).
add_executable(sensing_bench sensing_bench.cpp)
target_link_libraries(sensing_bench PRIVATE mforge::sim benchmark::benchmark)
mforge_apply_common(sensing_bench)

# casebase_bench: records/s of `mforge casebase train`'s loop (read, features, matching and learning) on
# a generated run log with obstacles (docs/benchmarks/casebase.md).
add_executable(casebase_bench casebase_bench.cpp)
target_link_libraries(casebase_bench PRIVATE mforge::casebase mforge::sim CLI11::CLI11)
mforge_apply_common(casebase_bench)
# A small run of both of its log shapes as a test (the rates are not checked; timing is not a test):
# the log that carries the features trains a library of the same size and episodes as the log of the
# same obstacles (deterministic; the obstacle log rounds them to 1e-4 m, which moves no decision here).
add_test(NAME CasebaseBench.FeatureLogTrainsAsTheObstacleLogDoes
         COMMAND sh -c "set -e; a=$($<TARGET_FILE:casebase_bench> --records 6000 --path ${CMAKE_CURRENT_BINARY_DIR}/smoke_obstacles.jsonl --passes read,features,train --memory-records 500 | grep 'cases,'); b=$($<TARGET_FILE:casebase_bench> --records 6000 --log-features --path ${CMAKE_CURRENT_BINARY_DIR}/smoke_features.jsonl --passes read,features,train | grep 'cases,'); echo \"obstacles: $a\"; echo \"features: $b\"; test -n \"$a\"; test \"$a\" = \"$b\"")

# rltrain_q_bench: records/s of `mforge rltrain q` (reader, Q-learning fields, replay and sweeps) on
# the run log of a generated QLEARN run (docs/benchmarks/rltrain.md).
add_executable(rltrain_q_bench rltrain_q_bench.cpp)
target_link_libraries(rltrain_q_bench PRIVATE mforge::rltrain mforge::sim mforge::cdlgen CLI11::CLI11)
mforge_apply_common(rltrain_q_bench)
