# Music front-end: decoding, librosa-0.9.2-exact features, tempo and beats. Deliberately
# torch-free so it builds in seconds and can be tested on its own.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET GLOBAL sndfile)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

add_library(troupe_audio STATIC
  beat.cpp chroma.cpp cqt.cpp decode.cpp features.cpp fft.cpp hpss.cpp mel.cpp mfcc.cpp
  onset.cpp resample.cpp slice.cpp stft.cpp tempogram.cpp tuning.cpp wav_write.cpp window.cpp)
target_link_libraries(troupe_audio PUBLIC troupe_core PRIVATE PkgConfig::SNDFILE PkgConfig::FFTW3)
troupe_warnings(troupe_audio)
# Nothing here reads errno; without it sqrt() compiles to the instruction and loops over
# magnitudes vectorise. Results are unchanged (sqrt is correctly rounded either way).
target_compile_options(troupe_audio PRIVATE -fno-math-errno)
