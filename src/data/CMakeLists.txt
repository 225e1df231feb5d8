# Dataset file formats without torch: the safe pickle reader and the pickle writer.
add_library(troupe_data STATIC pickle_value.cpp pickle_read.cpp pickle_write.cpp)
target_link_libraries(troupe_data PUBLIC troupe_core)
troupe_warnings(troupe_data)
