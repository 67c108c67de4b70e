# twinspind: threads, DDS (bus/), config, mode logic, backends.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(LIBGPS REQUIRED IMPORTED_TARGET libgps)  # gnss.source: gpsd (Debian libgps-dev)
find_package(Threads REQUIRED)

# config/sim.yaml is the embedded default configuration.
file(READ ${PROJECT_SOURCE_DIR}/config/sim.yaml TWINSPIN_SIM_YAML)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/daemon/embedded_config.h
     CONTENT "// Generated from config/sim.yaml by daemon/CMakeLists.txt.\n#pragma once\nnamespace twinspin::daemon {\ninline constexpr const char* kEmbeddedConfig = R\"yaml(@TWINSPIN_SIM_YAML@)yaml\";\n// Where relative paths of the embedded config resolve (dds.security.dir).\ninline constexpr const char* kEmbeddedConfigDir = \"@PROJECT_SOURCE_DIR@/config\";\n}\n"
     @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/sim.yaml)

file(GLOB TWINSPIN_DAEMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/bus/*.cpp)
list(REMOVE_ITEM TWINSPIN_DAEMON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/twinspind.cpp)
add_library(twinspin_daemon STATIC ${TWINSPIN_DAEMON_SOURCES})
twinspin_fuzz_coverage(twinspin_daemon)
target_include_directories(twinspin_daemon PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(twinspin_daemon PUBLIC twinspin_idl twinspin_ros_idl CycloneDDS::ddsc twinspin_common twinspin_config twinspin_sensors
                                             twinspin_fusion twinspin_motor spdlog::spdlog PkgConfig::SYSTEMD PkgConfig::LIBGPS
                                             Threads::Threads)

# The client library: commanding the daemon and its messages as text (twinspinctl's protocol).
add_library(twinspin_client STATIC client/command_client.cpp client/text.cpp)
target_link_libraries(twinspin_client PUBLIC twinspin_daemon)

add_executable(twinspind twinspind.cpp)
target_link_libraries(twinspind PRIVATE twinspin_daemon CLI11::CLI11)
include(GNUInstallDirs)
install(TARGETS twinspind RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The units expect /usr/bin and /etc/twinspin: a package maps <prefix>/etc to /etc.
install(FILES ${PROJECT_SOURCE_DIR}/config/twinspin.yaml ${PROJECT_SOURCE_DIR}/config/hardware.yaml
              ${PROJECT_SOURCE_DIR}/config/emulated-rig.yaml ${PROJECT_SOURCE_DIR}/config/sim.yaml
              ${PROJECT_SOURCE_DIR}/config/roudi.toml ${PROJECT_SOURCE_DIR}/config/cyclonedds-shm.xml
              ${PROJECT_SOURCE_DIR}/config/cyclonedds-udp.xml ${PROJECT_SOURCE_DIR}/config/cyclonedds-vehicle.xml
              ${PROJECT_SOURCE_DIR}/config/vehicle-network.yaml
        DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/twinspin)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/twinspind.service ${PROJECT_SOURCE_DIR}/systemd/twinspin-roudi.service
        DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/twinspin.sysusers.conf DESTINATION lib/sysusers.d
        RENAME twinspin.conf)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/60-twinspin.rules DESTINATION lib/udev/rules.d)
