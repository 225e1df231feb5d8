# Shared build settings for Troupe's libraries, programs and tests.

# The torch headers take most of the compile time, so every torch-using target reuses one
# precompiled header, built once by troupe_pch.
add_library(troupe_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/pch.cpp)
target_link_libraries(troupe_pch PUBLIC torch)
target_precompile_headers(troupe_pch PUBLIC <torch/torch.h>)

function(troupe_use_torch target)
  target_link_libraries(${target} PUBLIC torch)
  target_precompile_headers(${target} REUSE_FROM troupe_pch)
endfunction()

function(troupe_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()

# Executables link a fast allocator: glibc malloc made large-tensor work up to 2.6x slower here.
if(TROUPE_ALLOCATOR STREQUAL "tcmalloc")
  find_library(TROUPE_TCMALLOC NAMES tcmalloc_minimal libtcmalloc_minimal.so.4 REQUIRED)
endif()
function(troupe_link_allocator target)
  if(TROUPE_ALLOCATOR STREQUAL "tcmalloc")
    target_link_libraries(${target} PRIVATE ${TROUPE_TCMALLOC})
  endif()
endfunction()

# at::parallel_for runs on libtorch's OpenMP threads only in code compiled with OpenMP
# (ATen/ParallelOpenMP.h); elsewhere it silently runs the whole range on the calling thread.
# Sources that call it get OpenMP and skip the torch PCH (which is built without it). Call from
# the directory that defines the target.
find_package(OpenMP REQUIRED)
function(troupe_intra_op_parallel target)
  set_property(SOURCE ${ARGN} PROPERTY SKIP_PRECOMPILE_HEADERS ON)
  set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS ${OpenMP_CXX_FLAGS})
  target_link_libraries(${target} PRIVATE ${OpenMP_CXX_LIBRARIES})
endfunction()
