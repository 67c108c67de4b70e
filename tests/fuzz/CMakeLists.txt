# Every tests/fuzz/fuzz_<what>.cpp is one libFuzzer target. ctest runs each over its seed
# corpus tests/fuzz/corpus/<what>/ for TWINSPIN_FUZZ_SECONDS (test Fuzz.<what>); it fails
# on a crash, a sanitizer finding, an uncaught exception, a timeout or running out of
# memory. New inputs go to <build>/tests/fuzz/corpus/<what>/, crashes to
# <build>/tests/fuzz/<what>-crash-*. tools/fuzz.sh does long runs.
# 5 s: a smoke run of the seeds and a little beyond in every ASan stage; tools/fuzz.sh does the
# long runs (10^6 executions and more).
set(TWINSPIN_FUZZ_SECONDS 5 CACHE STRING "Seconds each Fuzz.* test runs its target")
file(GLOB TWINSPIN_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${TWINSPIN_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" what ${name})
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE twinspin_daemon twinspin_toolkit twinspin_sensors twinspin_fusion)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(found ${CMAKE_CURRENT_BINARY_DIR}/corpus/${what})
  file(MAKE_DIRECTORY ${found})
  add_test(NAME Fuzz.${what}
           COMMAND ${name} -max_total_time=${TWINSPIN_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${what}-
                   ${found} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${what})
  set_tests_properties(Fuzz.${what} PROPERTIES TIMEOUT 300)
endforeach()
