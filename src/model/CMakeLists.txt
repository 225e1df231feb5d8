# The two networks of TCDiff: the Dance-Beat Navigator (dbn/) and the trajectory-controllable
# denoiser (tcdiff/).
add_subdirectory(dbn)
add_subdirectory(tcdiff)
