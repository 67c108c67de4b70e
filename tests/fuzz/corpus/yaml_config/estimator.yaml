# twinspin estimator configuration: the defaults (MODEL.md Table 1, "after turn-on
# alignment"). Units are in the key names: _deg degrees, _dps °/s, _s seconds, _m metres.
# Used by twinspin-replay --config; every key is checked (unknown keys are refused).
filter:
  gyro_noise_a_dps: [0.033, 0.033, 0.033]   # white noise per axis, °/s per sample at 100 Hz
  gyro_noise_b_dps: [0.033, 0.033, 0.033]
  encoder_sigma_deg: 0.036                  # encoder white noise after calibration
  encoder_counts_per_rev: 10000             # quantisation 360°/counts
  theta_dps2_rthz: 6.0e-4                   # bias random-walk intensity, °/s²/√Hz
  sigma_bias0_dps: 0.01                     # initial σ of the gyro biases
  sigma_scale0: 0.002                       # initial σ of the scale errors (diagonal of C)
  sigma_misalignment0_deg: 1.0              # initial σ of the misalignments (off-diagonal of C)
  sigma_delta0_deg: 1.0                     # initial σ of the assembly angle δ
  delta_column: corrected                   # corrected | literal (MODEL.md §5 notes)
  correlated_noise: true                    # handle the noise shared by dynamics and pseudo-measurement
  rig_errors: true                          # true: estimate the gyros' g-sensitivity and IMU B's time
                                            # offset (MODEL.md §11); false: the thesis' 27-state filter
  sigma_g_sensitivity0_dpsg: 0.05           # initial σ of each entry of G_A, G_B, °/s/g
  sigma_time_offset0_ms: 5                  # initial σ of IMU B's time offset
  smoothing_half_window_s: 0.25             # fit window for the readings inside F; 0 = raw
bank:                                       # the adaptive grid bank over theta (MODEL.md §7)
  size: 1                                   # filters M, 1..32; 1 = the single EKF at filter.theta_dps2_rthz
  theta_min_dps2_rthz: 0.0                  # grid over the prior of theta, °/s²/√Hz
  theta_max_dps2_rthz: 3.0e-3
  spacing: uniform                          # uniform | geometric (geometric needs theta_min > 0)
  linearisation: combined                   # combined: one step model at the combined estimate | own: per filter
  forgetting_time_s: 0                      # log-weight decay time so theta^ can follow a change; 0 = none
  weight_floor: 1.0e-12                     # no mixing weight below this
  outlier_nis: 30                           # a step above this NIS in every filter does not move the weights
  collapse_time_s: 1.0                      # outliers in every filter this long: the bank resets
  locked_effective_count: 3                 # status "locked" when 1/sum(mu^2) is at most this
attitude:
  rate_source: both_imus                    # both_imus | thesis_imu_b (MODEL.md §6)
  coning_correction: true
  velocity_source: accelerometers           # accelerometers | none | external
  level_duration_s: 10                      # still time at the start averaged for levelling
  align_accelerometers: true               # fit both accelerometers' biases and the tilt while levelling (tables turning)
  accel_noise_mps2: 0.056                   # accelerometer white noise per sample at 100 Hz
  level_tilt_sigma_deg: 0.292               # 1-σ tilt after levelling: accelerometer bias / g (0.05 m/s²)
alignment:                                  # when the alignment (MODEL.md §8) ends: still, level_duration_s gone, sigmas below
  finish: auto                              # auto: by itself once the conditions hold | command: only on command
  max_tilt_sigma_deg: 0.3                   # largest 1-σ of pitch and roll at the end
  max_accel_bias_sigma_mps2: 0.05           # largest 1-σ of an accelerometer bias at the end (with align_accelerometers)
  still_window_s: 2                         # stillness test window
  still_margin: 2                           # still while body-rate RMS and specific-force σ stay below margin × noise
  still_gravity_tolerance_mps2: 0.2         # and | |f| − g | below this (raise it for uncalibrated accelerometers)
site:
  latitude_deg: 59.94
  height_m: 0
  heading_deg: 0                            # initial heading (no magnetometer on the MPU6050)
  heading_sigma_deg: 1.0                    # its 1-σ
encoders:                                   # calibration tables (MODEL.md §9) from twinspin-calibrate
  a: []                                     # [[k, a_deg, b_deg], ...]: error a cos(k phi) + b sin(k phi)
  b: []
temperature:                                # gyro bias temperature model from twinspin-calibrate temperature
  ref_c: 25                                 # reference temperature, °C
  gyro_a_dph_per_c: [0, 0, 0]               # bias change per °C, °/h/°C, sensor axes
  gyro_b_dph_per_c: [0, 0, 0]
gnss:                                       # the GNSS-aided mode (MODEL.md §8): GNSS velocity against the integrated one
  max_sigma_v_mps: 1.0                      # a fix reporting a worse velocity σ is rejected
  default_sigma_v_mps: 0.3                  # velocity σ per component when a fix reports none
  nis_gate: 13.8                            # χ² gate of the 2-dof velocity innovation (99.9 %)
  timeout_s: 2.0                            # no accepted fix this long (sample time): back to autonomous
  vertical_transport: true                  # while aided, v_E tan(lat) / R_λ from the aided velocity
  accel_noise_mps2_rthz: 0.0056             # velocity process noise: accelerometer white noise density
  residual_accel_bias_mps2_rthz: 0.06       # and the table-modulated accelerometer biases as white noise
  accel_bias_sigma0_mps2: 0.035             # initial σ of the specific-force bias states (x_b, y_b) when aiding starts
  accel_bias_random_walk_mps2_rs: 0.001     # their random walk, m/s²/√s
