# Layers both networks use.
add_library(troupe_model_common STATIC batch_shard.cpp device.cpp dropout.cpp ops.cpp rows.cpp)
target_link_libraries(troupe_model_common PUBLIC troupe_core)
troupe_use_torch(troupe_model_common)
troupe_warnings(troupe_model_common)
troupe_intra_op_parallel(troupe_model_common dropout.cpp rows.cpp)
