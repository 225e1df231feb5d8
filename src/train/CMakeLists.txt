# Training machinery shared by the DBN and the denoiser: optimizers and the weight EMA.
add_library(troupe_train STATIC adan.cpp ema.cpp)
target_link_libraries(troupe_train PUBLIC troupe_core)
troupe_use_torch(troupe_train)
troupe_warnings(troupe_train)
