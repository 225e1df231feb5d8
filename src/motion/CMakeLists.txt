# The motion core: rotations, SMPL skeleton and FK, up-axis, contacts, the 151-d vector,
# the normalizer, Savitzky-Golay smoothing and the (user-supplied) SMPL body mesh.
add_library(troupe_motion STATIC
  rotations.cpp skeleton.cpp up_axis.cpp contacts.cpp foot_lock.cpp representation.cpp normalizer.cpp savgol.cpp
  smpl_body.cpp)
target_link_libraries(troupe_motion PUBLIC troupe_core)
troupe_use_torch(troupe_motion)
troupe_warnings(troupe_motion)
