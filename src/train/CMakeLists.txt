# Training machinery shared by the DBN and the denoiser: optimizers, the weight EMA and the
# checkpoint plumbing (format stamps, config visitors, checked weight loading).
add_library(troupe_train STATIC adan.cpp ema.cpp)
target_link_libraries(troupe_train PUBLIC troupe_core)
troupe_use_torch(troupe_train)
troupe_warnings(troupe_train)
troupe_intra_op_parallel(troupe_train adan.cpp)

# Data-parallel training (distributed.h) on libtorch's c10d: Gloo where its headers are found
# (Debian: libgloo-dev), NCCL too where libtorch is a CUDA build that ships its header.
find_path(TROUPE_GLOO_INCLUDE gloo/algorithm.h)
find_file(TROUPE_C10D_GLOO_HEADER torch/csrc/distributed/c10d/ProcessGroupGloo.hpp PATHS ${TORCH_INCLUDE_DIRS}
  NO_DEFAULT_PATH)
find_file(TROUPE_C10D_NCCL_HEADER torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp PATHS ${TORCH_INCLUDE_DIRS}
  NO_DEFAULT_PATH)
find_path(TROUPE_NCCL_INCLUDE nccl.h)
add_library(troupe_distributed STATIC distributed.cpp launcher.cpp)
target_link_libraries(troupe_distributed PUBLIC troupe_core)
troupe_use_torch(troupe_distributed)
troupe_warnings(troupe_distributed)
if(TROUPE_GLOO_INCLUDE AND TROUPE_C10D_GLOO_HEADER)
  target_compile_definitions(troupe_distributed PRIVATE USE_C10D_GLOO TROUPE_WITH_GLOO)
  target_include_directories(troupe_distributed PRIVATE ${TROUPE_GLOO_INCLUDE})
  if(TORCH_CUDA_LIBRARIES AND TROUPE_C10D_NCCL_HEADER AND TROUPE_NCCL_INCLUDE)
    target_compile_definitions(troupe_distributed PRIVATE USE_C10D_NCCL TROUPE_WITH_NCCL)
  endif()
else()
  message(STATUS "c10d Gloo not found: Troupe trains in one process only")
endif()

# The two trainers on one loop (loop.h): `troupe train dbn|motion`.
add_library(troupe_trainers STATIC loop.cpp dbn_trainer.cpp motion_trainer.cpp)
target_link_libraries(troupe_trainers PUBLIC troupe_train troupe_distributed troupe_dbn troupe_diffusion troupe_dataset
  nlohmann_json::nlohmann_json spdlog::spdlog)
troupe_use_torch(troupe_trainers)
troupe_warnings(troupe_trainers)
