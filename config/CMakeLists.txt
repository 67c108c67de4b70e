# The loaders of the YAML files in this folder: checked reading of every key (yaml_fields),
# the estimator's options (estimator.yaml, the daemon's estimator: section) and the
# hardware's wiring (hardware.yaml).
file(GLOB TWINSPIN_CONFIG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(twinspin_config STATIC ${TWINSPIN_CONFIG_SOURCES})
twinspin_fuzz_coverage(twinspin_config)
target_include_directories(twinspin_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinspin_config PUBLIC twinspin_hw twinspin_fusion yaml-cpp spdlog::spdlog)
