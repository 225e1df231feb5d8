# Exports that open in animators' tools: GLB, BVH, SMPL pkl/npz, trajectories, motion.npz, and
# the .blend and FBX that Blender writes.
find_package(TinyGLTF REQUIRED)

# The Blender script, embedded as a string (as the viewer page is) so build/troupe needs no files
# at run time; editing it re-runs CMake.
set(blender_script ${CMAKE_CURRENT_SOURCE_DIR}/blender/troupe_blender.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${blender_script})
file(READ ${blender_script} TROUPE_BLENDER_SCRIPT)
configure_file(blender/blender_script.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/blender_script.cpp @ONLY)

add_library(troupe_export STATIC motion_file.cpp bvh.cpp glb.cpp smpl_files.cpp trajectories.cpp blender.cpp
  export.cpp ${CMAKE_CURRENT_BINARY_DIR}/blender_script.cpp)
target_link_libraries(troupe_export PUBLIC troupe_dataset troupe_motion troupe_audio
  PRIVATE troupe_viewer TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
troupe_use_torch(troupe_export)
troupe_warnings(troupe_export)
