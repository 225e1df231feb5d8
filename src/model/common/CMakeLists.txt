# Layers both networks use. (TrainingData names a music feature set, an enum of audio/features.h:
# no audio code is linked.)
add_library(troupe_model_common STATIC batch_shard.cpp checkpoint.cpp device.cpp dropout.cpp npz_archive.cpp ops.cpp
            rows.cpp training_data.cpp)
target_link_libraries(troupe_model_common PUBLIC troupe_core troupe_motion nlohmann_json::nlohmann_json)
troupe_use_torch(troupe_model_common)
troupe_warnings(troupe_model_common)
troupe_intra_op_parallel(troupe_model_common dropout.cpp rows.cpp)
