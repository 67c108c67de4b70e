# The bus types: idlc generates C (hence LANGUAGES C CXX at the top level).
# idlc_generate() makes an INTERFACE library whose generated .c would be compiled again
# into every target that links it; twinspin_idl compiles it once.
idlc_generate(TARGET twinspin_idl_generated FILES ${CMAKE_CURRENT_SOURCE_DIR}/twinspin.idl
              WARNINGS no-implicit-extensibility)
add_library(twinspin_idl STATIC)
target_link_libraries(twinspin_idl PRIVATE twinspin_idl_generated PUBLIC CycloneDDS::ddsc)
# Generated code: its headers are system headers for the compiler and clang-tidy.
target_include_directories(twinspin_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

# The ROS 2 message types the daemon publishes for ROS (ros/, written from the ROS 2 .msg
# definitions): generated under their package paths (sensor_msgs/msg/Imu.h, ...).
set(TWINSPIN_ROS_IDL ros/builtin_interfaces/msg/Time.idl ros/std_msgs/msg/Header.idl
                     ros/geometry_msgs/msg/Quaternion.idl ros/geometry_msgs/msg/Vector3.idl ros/sensor_msgs/msg/Imu.idl
                     ros/diagnostic_msgs/msg/KeyValue.idl ros/diagnostic_msgs/msg/DiagnosticStatus.idl
                     ros/diagnostic_msgs/msg/DiagnosticArray.idl)
idlc_generate(TARGET twinspin_ros_idl_generated FILES ${TWINSPIN_ROS_IDL} BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ros
              INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/ros WARNINGS no-implicit-extensibility)
add_library(twinspin_ros_idl STATIC)
target_link_libraries(twinspin_ros_idl PRIVATE twinspin_ros_idl_generated PUBLIC CycloneDDS::ddsc)
target_include_directories(twinspin_ros_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
