# Torch-free basics: errors, atomic writes, .npy files, logging and runtime set-up.
add_library(troupe_core STATIC atomic_file.cpp npy.cpp)
target_include_directories(troupe_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
troupe_warnings(troupe_core)
