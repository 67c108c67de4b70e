# Every tests/test_<name>.cpp is one GoogleTest executable; ctest discovers its cases.
include(GoogleTest)
file(GLOB TWINSPIN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(TWINSPIN_SANITIZE)
  # The allocation-counting tests replace malloc and operator new (support/malloc_counter.h),
  # which the sanitizers' allocator must own (ASan aborts before main). They run in the
  # ordinary build.
  list(FILTER TWINSPIN_TEST_SOURCES EXCLUDE REGEX "_no_allocation\\.cpp$")
endif()
foreach(src ${TWINSPIN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE twinspin_ctl twinspin_daemon twinspin_toolkit twinspin_common twinspin_config twinspin_hw twinspin_sensors twinspin_fusion twinspin_motor GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TWINSPIN_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools"
                                             TWINSPIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             TWINSPIN_DAEMON_PATH="$<TARGET_FILE:twinspind>")
  # Tests may run the tools (tests/support/tool_runner.h): building a test builds them.
  add_dependencies(${name} twinspin-sim twinspin-replay twinspin-eval twinspin-calibrate twinspin-hwcheck twinspinctl
                   twinspind)
  if(name MATCHES "^test_daemon_bus")
    # iceoryx 2.0 allows one RouDi per machine: the tests that start RouDi or need it
    # absent run one at a time (tests/support/daemon_runner.h); the label lets a script
    # run them apart from the rest (tools/sanitize.sh).
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RESOURCE_LOCK roudi LABELS roudi)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# The soak and kill check, short (tools/soak.sh): half an hour of samples on the virtual
# clock with commands, dropouts and outages, then 5 SIGKILLs at random points. UDP only,
# but one at a time with the tests that start RouDi: the machine-wide lock the daemon
# tests take (soak.sh takes it unless `flock /tmp/twinspin-roudi.lock ctest` holds it).
add_test(NAME Soak.short
         COMMAND ${PROJECT_SOURCE_DIR}/tools/soak.sh --lock /tmp/twinspin-roudi.lock --daemon $<TARGET_FILE:twinspind>
                 --ctl $<TARGET_FILE:twinspinctl> --kills 5 0.5)
set_tests_properties(Soak.short PROPERTIES RESOURCE_LOCK roudi TIMEOUT 300)
