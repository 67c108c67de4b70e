# What every program shares, whichever layer it belongs to (header-only).
add_library(twinspin_common INTERFACE)
target_include_directories(twinspin_common INTERFACE ${PROJECT_SOURCE_DIR})
