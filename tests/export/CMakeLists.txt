# Exports, each format checked by a reader we did not write (check_exports.py, the Khronos glTF
# validator, assimp), plus `troupe export` as a user runs it.
troupe_add_gtest(troupe_export_tests SOURCES export_test.cpp LIBS troupe_export)
troupe_use_torch(troupe_export_tests)
target_compile_definitions(troupe_export_tests PRIVATE
  TROUPE_EXPORT_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}" TROUPE_TOOLS_DIR="${PROJECT_BINARY_DIR}/tools"
  TROUPE_BINARY="$<TARGET_FILE:troupe>")
add_dependencies(troupe_export_tests troupe)
