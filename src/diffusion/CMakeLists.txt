# Diffusion around the denoiser: cosine schedule, trajectory-conditioned training losses, DDIM.
add_library(troupe_diffusion STATIC schedule.cpp ddim.cpp losses.cpp precision.cpp trajectory_diffusion.cpp)
target_link_libraries(troupe_diffusion PUBLIC troupe_tcdiff)
troupe_use_torch(troupe_diffusion)
troupe_warnings(troupe_diffusion)
