# Every tests/test_<name>.cpp is one GoogleTest executable; ctest discovers its cases.
include(GoogleTest)
file(GLOB TWINSPIN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${TWINSPIN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE twinspin_daemon twinspin_toolkit twinspin_common twinspin_config twinspin_hw twinspin_sensors twinspin_fusion twinspin_motor GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TWINSPIN_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools"
                                             TWINSPIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             TWINSPIN_DAEMON_PATH="$<TARGET_FILE:twinspind>")
  # Tests may run the tools (tests/support/tool_runner.h): building a test builds them.
  add_dependencies(${name} twinspin-sim twinspin-replay twinspin-eval twinspin-calibrate twinspin-hwcheck twinspinctl
                   twinspind)
  if(name MATCHES "^test_daemon_bus")
    # iceoryx 2.0 allows one RouDi per machine: the tests that start RouDi or need it
    # absent run one at a time (tests/support/daemon_runner.h).
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RESOURCE_LOCK roudi)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()
