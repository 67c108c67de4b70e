# Hardware drivers: the I2C bus and the MPU6050, the encoders, the time
# alignment, each behind an interface with a Linux implementation (i2c-dev, libgpiod 1.6)
# and an emulator that the tests drive.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIODCXX REQUIRED IMPORTED_TARGET libgpiodcxx>=1.6 libgpiod>=1.6)
file(GLOB TWINSPIN_HW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(twinspin_hw STATIC ${TWINSPIN_HW_SOURCES})
target_include_directories(twinspin_hw PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinspin_hw PUBLIC twinspin_fusion twinspin_motor spdlog::spdlog PRIVATE PkgConfig::GPIODCXX)
