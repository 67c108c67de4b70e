# Benchmarks: programs that print tables (accuracy) and Google Benchmark timings.
file(GLOB TWINSPIN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${TWINSPIN_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(bench_${name} PRIVATE twinspin_toolkit benchmark::benchmark)
endforeach()
# bench_daemon runs twinspind as a separate process.
target_link_libraries(bench_daemon PRIVATE twinspin_daemon)
target_compile_definitions(bench_daemon PRIVATE TWINSPIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                TWINSPIN_DAEMON_PATH="$<TARGET_FILE:twinspind>")
add_dependencies(bench_daemon twinspind)
