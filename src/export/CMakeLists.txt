# Exports that open in animators' tools: GLB, BVH, SMPL pkl/npz, trajectories, and motion.npz.
find_package(TinyGLTF REQUIRED)
add_library(troupe_export STATIC motion_file.cpp bvh.cpp glb.cpp smpl_files.cpp trajectories.cpp export.cpp)
target_link_libraries(troupe_export PUBLIC troupe_dataset troupe_motion troupe_audio
  PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
troupe_use_torch(troupe_export)
troupe_warnings(troupe_export)
