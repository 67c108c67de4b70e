add_library(twinspin_motor STATIC modulation_law.cpp)
target_include_directories(twinspin_motor PUBLIC ${PROJECT_SOURCE_DIR})
