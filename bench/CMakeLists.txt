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
