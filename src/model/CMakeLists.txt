# The two networks of TCDiff: the Dance-Beat Navigator (dbn/) and the trajectory-controllable
# denoiser (tcdiff/), and the layers they share (common/).
add_subdirectory(common)
add_subdirectory(dbn)
add_subdirectory(tcdiff)
