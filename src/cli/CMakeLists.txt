# build/troupe: git-style subcommands, one file each under commands/.
add_executable(troupe main.cpp progress.cpp device_option.cpp
  commands/generate.cpp commands/edit.cpp commands/trajectories.cpp commands/synth.cpp commands/data.cpp commands/train.cpp commands/export.cpp
  commands/view.cpp commands/features.cpp commands/beats.cpp commands/model.cpp commands/inspect.cpp
  commands/skeleton.cpp commands/eval.cpp)
target_compile_definitions(troupe PRIVATE TROUPE_VERSION="${PROJECT_VERSION}")
target_link_libraries(troupe PRIVATE troupe_generate troupe_eval_clips troupe_synth troupe_dataset troupe_trainers troupe_export
  troupe_viewer troupe_tcdiff troupe_audio troupe_motion CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
troupe_use_torch(troupe)
troupe_link_allocator(troupe)
troupe_warnings(troupe)
set_target_properties(troupe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
