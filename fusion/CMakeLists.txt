# Pure math: no threads, no I/O, no DDS, no logging. Everything else depends on it.
add_library(twinspin_fusion STATIC
  frames.cpp
  earth.cpp
  truth_model.cpp
  state_layout.cpp
  estimate.cpp
  attitude.cpp
  single_imu_baseline.cpp
  rate_model.cpp
  error_filter.cpp
  covariance_kernels.cpp
  gravity_update.cpp
  earth_rate_update.cpp
  earth_rate_updater.cpp
  gravity_updater.cpp
  alignment.cpp
  error_prior.cpp
  magnetometer_heading.cpp
  grid_bank.cpp
  theta_posterior.cpp
  reading_smoother.cpp
  filter_readings.cpp
  encoder_harmonics.cpp
  encoder_calibration.cpp
  accel_bias_alignment.cpp
  stillness_detector.cpp
  temperature_calibration.cpp
  twin_estimator.cpp
  twin_estimator_gnss.cpp
)
target_include_directories(twinspin_fusion PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(twinspin_fusion PUBLIC Eigen3::Eigen)
twinspin_math_sanitize(twinspin_fusion)
# The kernels' AVX2 build fuses its multiply-adds (fusion/covariance_kernels.h); the
# baseline build has no fused instruction to contract to.
set_property(SOURCE covariance_kernels.cpp APPEND PROPERTY COMPILE_OPTIONS -ffp-contract=fast)
