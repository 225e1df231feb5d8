# Whole-song generation: the two stages (trajectories, then motion by windows), the model
# directory, report.json and the output folder.
add_library(troupe_generate STATIC model_description.cpp models.cpp pipeline.cpp edit.cpp start_pose.cpp report.cpp output.cpp)
target_link_libraries(troupe_generate PUBLIC troupe_dbn troupe_tcdiff troupe_diffusion troupe_control troupe_eval troupe_dataset troupe_export troupe_viewer
  PRIVATE spdlog::spdlog)
target_compile_definitions(troupe_generate PRIVATE
  TROUPE_BUNDLED_MODEL_DIR="${PROJECT_SOURCE_DIR}/models/troupe-synth-v3")
troupe_use_torch(troupe_generate)
troupe_warnings(troupe_generate)
