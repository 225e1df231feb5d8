# Evaluation metrics (metrics.md): AIST++ features, Fréchet distance and diversity, beat alignment,
# PFC, the group metrics GMR/GMC/TIF, spacing extras, named protocols and the evaluate() report.
add_library(troupe_eval STATIC
  features.cpp frechet.cpp beat_alignment.cpp pfc.cpp group.cpp tif.cpp mesh_tif.cpp spacing.cpp protocol.cpp
  evaluate.cpp)
# FCL (Debian libfcl-dev) for the mesh TIF's triangle-mesh collision tests.
find_package(fcl REQUIRED)
target_link_libraries(troupe_eval PUBLIC troupe_motion nlohmann_json::nlohmann_json PRIVATE fcl)
troupe_use_torch(troupe_eval)
troupe_warnings(troupe_eval)

# `troupe eval`'s inputs and report: clips from generate outputs, datasets and caches, scored
# overall and per dancer count. Its own library so that the metrics stay free of file formats
# (troupe_generate links troupe_eval).
add_library(troupe_eval_clips STATIC clips.cpp clip_report.cpp)
target_link_libraries(troupe_eval_clips PUBLIC troupe_eval troupe_export troupe_dataset troupe_audio)
troupe_use_torch(troupe_eval_clips)
troupe_warnings(troupe_eval_clips)
