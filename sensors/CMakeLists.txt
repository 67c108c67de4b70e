# Sensor side: the rig simulator (sim/) and the interchange formats (csv/).
# The hardware drivers (hw/) are a library of their own behind the same interfaces.
file(GLOB TWINSPIN_SENSORS_CSV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/csv/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB TWINSPIN_SENSORS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_library(twinspin_sensors STATIC ${TWINSPIN_SENSORS_CSV_SOURCES} ${TWINSPIN_SENSORS_SIM_SOURCES})
twinspin_fuzz_coverage(twinspin_sensors ${TWINSPIN_SENSORS_CSV_SOURCES})
twinspin_math_sanitize(twinspin_sensors ${TWINSPIN_SENSORS_SIM_SOURCES})
target_include_directories(twinspin_sensors PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinspin_sensors PUBLIC twinspin_fusion twinspin_motor yaml-cpp)
add_subdirectory(hw)
