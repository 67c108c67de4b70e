# Every tools/<name>.cpp is one command-line program called <name>.
file(GLOB TWINSPIN_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB TWINSPIN_TOOLKIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp)
add_library(twinspin_toolkit STATIC ${TWINSPIN_TOOLKIT_SOURCES})
twinspin_fuzz_coverage(twinspin_toolkit)
target_include_directories(twinspin_toolkit PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinspin_toolkit PUBLIC twinspin_common twinspin_config twinspin_hw twinspin_sensors twinspin_fusion CLI11::CLI11 spdlog::spdlog)
foreach(src ${TWINSPIN_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE twinspin_toolkit)
endforeach()
# twinspinctl is the CLI over daemon/client (the DDS protocol, daemon/bus); its own pieces are in ctl/.
file(GLOB TWINSPIN_CTL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ctl/*.cpp)
add_library(twinspin_ctl STATIC ${TWINSPIN_CTL_SOURCES})
target_include_directories(twinspin_ctl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinspin_ctl PUBLIC twinspin_daemon twinspin_sensors)
target_link_libraries(twinspinctl PRIVATE twinspin_ctl twinspin_client twinspin_daemon)
install(TARGETS twinspinctl RUNTIME DESTINATION bin)
# twinspin-plot is Python (Debian's python3-numpy and python3-matplotlib): copied beside the
# other tools in the build tree, installed with them.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/twinspin-plot ${CMAKE_CURRENT_BINARY_DIR}/twinspin-plot COPYONLY)
install(PROGRAMS ${CMAKE_CURRENT_SOURCE_DIR}/twinspin-plot DESTINATION bin)
