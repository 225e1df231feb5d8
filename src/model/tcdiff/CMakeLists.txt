# The trajectory-controllable denoiser: Fusion Projection, Multi-Dancer Transformer, Footwork Adaptor.
add_library(troupe_tcdiff STATIC
  config.cpp layers.cpp fusion_projection.cpp footwork_adaptor.cpp music_encoder.cpp
  multi_dancer_transformer.cpp denoiser.cpp flops.cpp checkpoint.cpp cpu_kernels.cpp)
target_link_libraries(troupe_tcdiff PUBLIC troupe_model_common troupe_motion)
troupe_use_torch(troupe_tcdiff)
troupe_warnings(troupe_tcdiff)
# The CPU kernels' loops vectorise only with -fno-trapping-math
# (model/common/vector_math.h), and their at::parallel_for needs OpenMP.
set_property(SOURCE cpu_kernels.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-trapping-math)
troupe_intra_op_parallel(troupe_tcdiff cpu_kernels.cpp)
