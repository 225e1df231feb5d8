# The Denoiser and the DBN whole, on the CPU kernels and on the references (model/common/ops.h).
troupe_add_gtest(troupe_reference_path_tests SOURCES reference_path_test.cpp LIBS troupe_diffusion troupe_dbn)
troupe_use_torch(troupe_reference_path_tests)
