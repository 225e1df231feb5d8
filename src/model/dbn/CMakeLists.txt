# The Dance-Beat Navigator (TCDiff §3.2): music -> every dancer's floor trajectory.
add_library(troupe_dbn STATIC config.cpp navigator.cpp losses.cpp generate.cpp floor_limits.cpp checkpoint.cpp)
target_link_libraries(troupe_dbn PUBLIC troupe_motion troupe_train)
troupe_use_torch(troupe_dbn)
troupe_warnings(troupe_dbn)
