# The Dance-Beat Navigator (TCDiff §3.2): music -> every dancer's floor trajectory.
add_library(troupe_dbn STATIC config.cpp navigator.cpp causal_attention.cpp temporal_lstm.cpp losses.cpp generate.cpp
  floor_limits.cpp checkpoint.cpp causal_attention_kernel.cpp lstm_kernel.cpp)
target_link_libraries(troupe_dbn PUBLIC troupe_model_common troupe_motion)
troupe_use_torch(troupe_dbn)
troupe_warnings(troupe_dbn)
# The kernels are torch-free; -fno-trapping-math lets GCC turn their clamps into vector min/max
# (nothing reads floating-point exception flags), which their loops need to vectorise.
# Their 16-float vector helpers are always inlined, so the ABI GCC warns about (passing such
# vectors to a function of the baseline clone) is never used: -Wno-psabi.
set_source_files_properties(causal_attention_kernel.cpp lstm_kernel.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON
  COMPILE_OPTIONS "-fno-trapping-math;-Wno-psabi")
troupe_intra_op_parallel(troupe_dbn causal_attention.cpp temporal_lstm.cpp)
