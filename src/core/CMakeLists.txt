# Torch-free basics: errors, atomic writes, .npy/.npz files, logging and runtime set-up.
# libzip through pkg-config: Debian's libzip CMake package fails unless the zip tools are installed.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)  # GLOBAL: fuzz_model_file rezips too
add_library(troupe_core STATIC atomic_file.cpp input.cpp mapped_file.cpp npy.cpp npz.cpp parallel.cpp)
find_package(Threads REQUIRED)
target_link_libraries(troupe_core PRIVATE PkgConfig::LIBZIP PUBLIC Threads::Threads)
target_include_directories(troupe_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
troupe_warnings(troupe_core)
