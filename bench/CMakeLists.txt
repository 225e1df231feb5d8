find_package(benchmark REQUIRED)

# troupe_add_bench(NAME SOURCES... LIBS ...): a Google Benchmark program under build/bench/.
function(troupe_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
  troupe_link_allocator(${name})
  troupe_warnings(${name})
endfunction()

troupe_add_bench(bench_motion SOURCES bench_motion.cpp LIBS troupe_motion)
troupe_use_torch(bench_motion)

troupe_add_bench(bench_dbn SOURCES bench_dbn.cpp LIBS troupe_trainers)
troupe_use_torch(bench_dbn)
troupe_add_bench(bench_eval SOURCES bench_eval.cpp LIBS troupe_eval)
troupe_use_torch(bench_eval)
target_include_directories(bench_eval PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # the test bodies (common/box_body.h)

troupe_add_bench(bench_audio SOURCES bench_audio.cpp LIBS troupe_audio)

troupe_add_bench(bench_tcdiff SOURCES bench_tcdiff.cpp LIBS troupe_trainers troupe_synth)
troupe_use_torch(bench_tcdiff)

troupe_add_bench(bench_data_parallel SOURCES bench_data_parallel.cpp LIBS troupe_distributed troupe_tcdiff)
troupe_use_torch(bench_data_parallel)
