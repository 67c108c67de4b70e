# The tables: the modulation law (MODEL.md §1), its limited profile, the controller, the
# step generators (libgpiod 1.6 thread; simulated table).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIODCXX_MOTOR REQUIRED IMPORTED_TARGET libgpiodcxx>=1.6 libgpiod>=1.6)
find_package(Threads REQUIRED)
add_library(twinspin_motor STATIC
  modulation_law.cpp
  table_profile.cpp
  table_controller.cpp
  simulated_table.cpp
  gpiod_step_generator.cpp
)
target_include_directories(twinspin_motor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinspin_motor PUBLIC spdlog::spdlog Threads::Threads PRIVATE PkgConfig::GPIODCXX_MOTOR)
