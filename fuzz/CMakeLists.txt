# libFuzzer harnesses, one per parser of untrusted input (docs/fuzzing.md). Built only with
# -DTROUPE_BUILD_FUZZ=ON by clang, with every target compiled for ASan + UBSan + fuzzer coverage:
# scripts/fuzz.sh configures build-fuzz/ that way, builds these and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz harnesses need clang (libFuzzer); see scripts/fuzz.sh")
endif()

# troupe_add_fuzzer(NAME [SOURCES ...] LIBS ...): fuzz_NAME from NAME.cpp and SOURCES.
function(troupe_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_${name} ${name}.cpp ${F_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  troupe_warnings(fuzz_${name})
endfunction()

troupe_add_fuzzer(pickle LIBS troupe_data)
troupe_add_fuzzer(npy LIBS troupe_core)
troupe_add_fuzzer(npz LIBS troupe_core)
# The decoder alone, not all of troupe_audio: its resampler uses GCC's vector builtins.
troupe_add_fuzzer(audio SOURCES ${PROJECT_SOURCE_DIR}/src/audio/decode.cpp LIBS troupe_core PkgConfig::SNDFILE)
troupe_add_fuzzer(plan LIBS troupe_control)

# The readers of motion: what they need of troupe_dataset and troupe_export, whose other parts
# (audio features, exporters) are not parsers.
add_library(fuzz_motion_readers OBJECT ${PROJECT_SOURCE_DIR}/src/data/aioz.cpp ${PROJECT_SOURCE_DIR}/src/export/motion_file.cpp)
target_link_libraries(fuzz_motion_readers PUBLIC troupe_motion troupe_data)
troupe_use_torch(fuzz_motion_readers)
troupe_add_fuzzer(motion LIBS fuzz_motion_readers)
troupe_add_fuzzer(aioz LIBS fuzz_motion_readers)
troupe_add_fuzzer(checkpoint LIBS troupe_model_files)
# Network files: the mutator rezips what it changed, with troupe_core's libzip.
troupe_add_fuzzer(model_file LIBS troupe_model_files PkgConfig::LIBZIP)
# model.json's reader alone: the rest of troupe_generate is the networks, which fuzz_model_file and
# fuzz_checkpoint load.
troupe_add_fuzzer(model_json SOURCES ${PROJECT_SOURCE_DIR}/src/generate/model_description.cpp LIBS troupe_core nlohmann_json::nlohmann_json)
