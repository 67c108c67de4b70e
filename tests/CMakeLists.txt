# Every tests/test_<name>.cpp is one GoogleTest executable; ctest discovers its cases.
include(GoogleTest)
file(GLOB TWINSPIN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(TWINSPIN_SANITIZE)
  # The allocation-counting tests replace malloc and operator new (support/malloc_counter.h),
  # which the sanitizers' allocator must own (ASan aborts before main). They run in the
  # ordinary build.
  list(FILTER TWINSPIN_TEST_SOURCES EXCLUDE REGEX "_no_allocation\\.cpp$")
endif()
set(TWINSPIN_TEST_PROGRAMS twinspin-sim twinspin-replay twinspin-eval twinspin-calibrate twinspin-hwcheck twinspinctl
                           twinspind twinspin-covariance)
# What every test target compiles and links with (one function: the precompiled header is
# only valid for targets compiled exactly like the one that made it).
function(twinspin_test_usage target)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE twinspin_daemon twinspin_ctl twinspin_toolkit twinspin_common twinspin_config twinspin_hw
                                          twinspin_sensors twinspin_fusion twinspin_motor GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE TWINSPIN_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools"
                                               TWINSPIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               TWINSPIN_DAEMON_PATH="$<TARGET_FILE:twinspind>")
endfunction()
if(TWINSPIN_PCH)
  # Made once, used by every test: gtest, Eigen, spdlog, yaml-cpp and the standard headers
  # take most of a test file's parse time.
  add_library(twinspin_test_pch OBJECT support/precompiled.cpp)
  twinspin_test_usage(twinspin_test_pch)
  target_precompile_headers(twinspin_test_pch PRIVATE support/precompiled.h)
endif()

# Daemon tests on the bus whose every process has dds.shared_memory off: no RouDi starting
# or stopping anywhere touches them, so they run beside the others (each test has its own
# DDS domain and topic prefix). test_daemon_bus_netns stays under the lock: it builds
# network namespaces.
set(TWINSPIN_UDP_ONLY_BUS_TESTS test_daemon_bus_emulated_rig test_daemon_bus_gpsd test_daemon_bus_notify
                                test_daemon_bus_record test_daemon_bus_state)
foreach(src ${TWINSPIN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  twinspin_test_usage(${name})
  if(TWINSPIN_PCH)
    target_precompile_headers(${name} REUSE_FROM twinspin_test_pch)
  endif()
  # Tests may run the programs (tests/support/tool_runner.h): building a test builds those it
  # names ("twinspin-sim") and, through the daemon runner, twinspind and twinspinctl. A program
  # a test runs but does not name fails that test with "not built", never silently. Building
  # only what a test runs keeps the sanitizer trees small (tools/sanitize.sh tsan).
  file(READ ${src} test_text)
  set(programs "")
  if(test_text MATCHES "tests/support/daemon_runner.h|TWINSPIN_DAEMON_PATH")
    list(APPEND programs twinspind twinspinctl)
  endif()
  foreach(program ${TWINSPIN_TEST_PROGRAMS})
    string(FIND "${test_text}" "\"${program}\"" at)
    if(at GREATER -1)
      list(APPEND programs ${program})
    endif()
  endforeach()
  if(programs)
    list(REMOVE_DUPLICATES programs)
    add_dependencies(${name} ${programs})
  endif()
  if(name MATCHES "^test_daemon_bus" AND NOT name IN_LIST TWINSPIN_UDP_ONLY_BUS_TESTS)
    # iceoryx 2.0 allows one RouDi per machine: the tests that start RouDi or need it
    # absent, and those whose daemon would use shared memory if one ran (dds.shared_memory:
    # auto, which a RouDi stopping under them ends), run one at a time
    # (tests/support/daemon_runner.h); the label lets a script run them apart from the rest.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RESOURCE_LOCK roudi LABELS roudi)
  elseif(name IN_LIST TWINSPIN_UDP_ONLY_BUS_TESTS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS daemon_udp)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()

# The soak and kill check, short (tools/soak.sh): half an hour of samples on the virtual
# clock with commands, dropouts and outages, then 5 SIGKILLs at random points. UDP only,
# but one at a time with the tests that start RouDi: the machine-wide lock the daemon
# tests take (soak.sh takes it unless `flock /tmp/twinspin-roudi.lock ctest` holds it).
# Under AddressSanitizer RSS is the allocator's quarantine filling up, not the daemon's
# memory: not judged there (LeakSanitizer checks leaks at the daemon's exit).
# A sanitizer tree runs a shorter soak, 0.2 h and 3 kills: still one IMU dropout (at 300 s),
# one GNSS outage (at 600 s), commands and saves throughout, in about a third of the time (the
# daemon runs ~7x slower there; 0.5 h took 162 s of the ASan stage's 2 cores, at its end).
set(TWINSPIN_SOAK_ARGS)
set(TWINSPIN_SOAK_HOURS 0.5)
set(TWINSPIN_SOAK_KILLS 5)
if(TWINSPIN_SANITIZE)
  set(TWINSPIN_SOAK_HOURS 0.2)
  set(TWINSPIN_SOAK_KILLS 3)
endif()
if(TWINSPIN_SANITIZE MATCHES "address")
  list(APPEND TWINSPIN_SOAK_ARGS --no-rss-check)
endif()
add_test(NAME Soak.short
         COMMAND ${PROJECT_SOURCE_DIR}/tools/soak.sh --lock /tmp/twinspin-roudi.lock --daemon $<TARGET_FILE:twinspind>
                 --ctl $<TARGET_FILE:twinspinctl> --kills ${TWINSPIN_SOAK_KILLS} ${TWINSPIN_SOAK_ARGS}
                 ${TWINSPIN_SOAK_HOURS})
# A sanitizer tree's daemon starts and runs several times slower (the kills restart it).
# COST: the longest test starts first (ctest orders a fresh tree's tests by it), so that the
# others fill the second core beside it; defined last, it started last and ran alone for
# ~90 s at the end of the ASan stage.
if(TWINSPIN_SANITIZE)
  set_tests_properties(Soak.short PROPERTIES RESOURCE_LOCK roudi TIMEOUT 900 COST 1000)
else()
  set_tests_properties(Soak.short PROPERTIES RESOURCE_LOCK roudi TIMEOUT 300 COST 1000)
endif()
