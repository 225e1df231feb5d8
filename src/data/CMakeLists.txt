# Dataset file formats without torch: the safe pickle reader and the pickle writer.
add_library(troupe_data STATIC pickle_value.cpp pickle_read.cpp pickle_write.cpp)
target_link_libraries(troupe_data PUBLIC troupe_core)
troupe_warnings(troupe_data)

# Datasets in the AIOZ-GDance layout and the prepared training cache.
add_library(troupe_dataset STATIC aioz.cpp cache.cpp prepare.cpp)
target_link_libraries(troupe_dataset PUBLIC troupe_data troupe_audio troupe_motion nlohmann_json::nlohmann_json)
troupe_use_torch(troupe_dataset)
troupe_warnings(troupe_dataset)
