troupe_add_gtest(troupe_model_common_tests SOURCES batch_shard_test.cpp dropout_test.cpp rows_test.cpp vector_math_test.cpp LIBS troupe_model_common)
troupe_use_torch(troupe_model_common_tests)

# Checkpoint plumbing and both networks' checkpoints.
troupe_add_gtest(troupe_checkpoint_tests SOURCES checkpoint_test.cpp npz_archive_test.cpp LIBS troupe_dbn troupe_tcdiff)
troupe_use_torch(troupe_checkpoint_tests)
