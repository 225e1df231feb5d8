# Exports, each format checked by a reader we did not write (check_exports.py, the Khronos glTF
# validator, assimp), plus `troupe export` as a user runs it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)  # the hostile archives (tests/common/zip_members.h)
troupe_add_gtest(troupe_export_tests SOURCES export_test.cpp LIBS troupe_export PkgConfig::LIBZIP)
troupe_use_torch(troupe_export_tests)
target_compile_definitions(troupe_export_tests PRIVATE
  TROUPE_EXPORT_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}" TROUPE_TOOLS_DIR="${PROJECT_BINARY_DIR}/tools"
  TROUPE_BINARY="$<TARGET_FILE:troupe>")
add_dependencies(troupe_export_tests troupe)

# The GLB and BVH as three.js's GLTFLoader and BVHLoader read them in headless Chromium (skipped
# when Chromium is not installed).
add_test(NAME export_three_loaders_in_chromium
  COMMAND ${TROUPE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/three_loaders_test.mjs
    --troupe $<TARGET_FILE:troupe> --work ${CMAKE_CURRENT_BINARY_DIR}/three_loaders_test)
set_tests_properties(export_three_loaders_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)

# Blender (Debian's 3.4 or newer) opens the GLB, each BVH, the FBX (SMPL and Mixamo names) and the
# .blend with its own importers: one armature per dancer, bones on motion.npz's joints within 1 cm,
# the .blend's actions, fps, music and camera (skipped when Blender is not installed).
add_test(NAME export_opens_in_blender
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/blender_test.py
    --troupe $<TARGET_FILE:troupe> --work ${CMAKE_CURRENT_BINARY_DIR}/blender_test)
set_tests_properties(export_opens_in_blender PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
