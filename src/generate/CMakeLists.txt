# Whole-song generation: the two stages (trajectories, then motion by windows), the model
# directory, report.json and the output folder.
# A model directory's description and network files, readable (and fuzzed) without the rest.
add_library(troupe_model_files STATIC model_description.cpp model_files.cpp)
target_link_libraries(troupe_model_files PUBLIC troupe_dbn troupe_tcdiff nlohmann_json::nlohmann_json)
troupe_use_torch(troupe_model_files)
troupe_warnings(troupe_model_files)

add_library(troupe_generate STATIC models.cpp pipeline.cpp edit.cpp start_pose.cpp report.cpp output.cpp)
target_link_libraries(troupe_generate PUBLIC troupe_model_files troupe_dbn troupe_tcdiff troupe_diffusion troupe_control troupe_eval troupe_dataset troupe_export troupe_viewer
  PRIVATE spdlog::spdlog)
target_compile_definitions(troupe_generate PRIVATE
  TROUPE_BUNDLED_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/troupe-synth-v3")
troupe_use_torch(troupe_generate)
troupe_warnings(troupe_generate)
