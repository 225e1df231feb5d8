# The Dance-Beat Navigator (TCDiff §3.2): music -> every dancer's floor trajectory.
add_library(troupe_dbn STATIC config.cpp navigator.cpp causal_attention.cpp causal_attention_kernel.cpp losses.cpp
  generate.cpp floor_limits.cpp checkpoint.cpp)
target_link_libraries(troupe_dbn PUBLIC troupe_motion troupe_train)
troupe_use_torch(troupe_dbn)
troupe_warnings(troupe_dbn)
# The attention kernel is torch-free; -fno-trapping-math lets GCC turn its clamps into vector
# min/max (we never read floating-point exception flags), which the loops need to vectorise.
set_source_files_properties(causal_attention_kernel.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON
  COMPILE_OPTIONS -fno-trapping-math)
