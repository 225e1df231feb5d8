# Training machinery shared by the DBN and the denoiser: optimizers, the weight EMA and the
# checkpoint plumbing (format stamps, config visitors, checked weight loading).
add_library(troupe_train STATIC adan.cpp ema.cpp checkpoint.cpp)
target_link_libraries(troupe_train PUBLIC troupe_core)
troupe_use_torch(troupe_train)
troupe_warnings(troupe_train)
troupe_intra_op_parallel(troupe_train adan.cpp)

# The two trainers on one loop (loop.h): `troupe train dbn|motion`.
add_library(troupe_trainers STATIC loop.cpp dbn_trainer.cpp motion_trainer.cpp)
target_link_libraries(troupe_trainers PUBLIC troupe_train troupe_dbn troupe_diffusion troupe_dataset
  nlohmann_json::nlohmann_json spdlog::spdlog)
troupe_use_torch(troupe_trainers)
troupe_warnings(troupe_trainers)
