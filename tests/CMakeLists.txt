find_package(GTest REQUIRED)
include(GoogleTest)

# Reference data shared by the project (librosa goldens, ...) lives beside the checkout.
set(TROUPE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The project's shared/ folder")

# troupe_add_gtest(NAME SOURCES... LIBS ...): one GoogleTest program per module, each test case
# registered with ctest.
function(troupe_add_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    TROUPE_SHARED_DIR="${TROUPE_SHARED_DIR}" TROUPE_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  troupe_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(dataset)
add_subdirectory(audio)
add_subdirectory(motion)
add_subdirectory(eval)
add_subdirectory(model/common)
add_subdirectory(model/dbn)
add_subdirectory(model/ops)
add_subdirectory(cli)
add_subdirectory(model/tcdiff)
add_subdirectory(diffusion)
add_subdirectory(train)
add_subdirectory(control)
add_subdirectory(synth)
add_subdirectory(viewer)
add_subdirectory(export)
add_subdirectory(generate)
