troupe_add_gtest(troupe_motion_tests
  SOURCES rotations_test.cpp skeleton_test.cpp foot_lock_test.cpp representation_test.cpp savgol_test.cpp
    smpl_body_test.cpp
  LIBS troupe_motion)
troupe_use_torch(troupe_motion_tests)
