# twinspin hardware: wiring and driver settings of the rig (docs/hardware.md).
# Every key is checked: an unknown key, a wrong type or a value out of range is an error
# naming this file, the line and the key. Units are in the key names (_deg, _dps, _us).
# GPIO line numbers are offsets on gpio_chip; a line may be used once only.

i2c_bus: /dev/i2c-1          # both IMUs on one bus
gpio_chip: gpiochip0         # name, path or label of the GPIO chip
step_rt_priority: 80         # SCHED_FIFO priority of the step threads (needs CAP_SYS_NICE / LimitRTPRIO)

imu_a:
  address: 0x68              # AD0 low
  accepted_who_am_i: [0x68, 0x70, 0x98]   # genuine MPU6050, and clones that behave alike
  int_line: 17               # INT (data ready) on this GPIO line; -1: not wired (stamps from read times)
  axes: [x, y, z]            # model sensor axis i = this chip axis (signed): the mounting on table A
  dlpf_cfg: 3                # CONFIG DLPF_CFG: 42 Hz, 4.8 ms delay, 1 kHz gyro rate
  sample_rate_div: 9         # SMPLRT_DIV: 1 kHz / (1 + 9) = 100 Hz
  gyro_range_dps: 500        # 250, 500, 1000 or 2000
  accel_range_g: 4           # 2, 4, 8 or 16
  max_frames_per_read: 8     # FIFO frames (14 bytes) per I2C transfer
  readback_interval_s: 0.1   # one configuration register checked this often
  max_consecutive_failures: 10   # then the IMU is "lost" and re-initialised
  reinit_interval_s: 0.5     # while lost, a full initialisation is tried this often

imu_b:
  address: 0x69              # AD0 high
  accepted_who_am_i: [0x68, 0x70, 0x98]
  int_line: 27
  axes: [x, y, z]
  dlpf_cfg: 3
  sample_rate_div: 9
  gyro_range_dps: 500
  accel_range_g: 4
  max_frames_per_read: 8
  readback_interval_s: 0.1
  max_consecutive_failures: 10
  reinit_interval_s: 0.5

encoder_a:
  line_a: 5
  line_b: 6
  line_index: 13
  counts_per_rev: 10000      # after x4 decoding (0.036 deg)
  index_tolerance_counts: 2  # index-to-index differences up to this are not a loss
  resync_on_index: true      # correct a detected loss (it is reported either way)
  invert: false              # count the other way

encoder_b:
  line_a: 19
  line_b: 26
  line_index: 12
  counts_per_rev: 10000
  index_tolerance_counts: 2
  resync_on_index: true
  invert: false

# The tables: wiring, stepping and the controller's limits. The law they follow is the
# daemon configuration's `tables:` section (config/twinspin.yaml), the one place it is set.
table_a:
  step_line: 20
  dir_line: 21
  enable_line: 16
  enable_active_low: true    # TB6600 ENA: low enables the output stage
  dir_inverted: false
  steps_per_rev: 3200        # microsteps per table revolution: 200 full steps x 16 x gear 1
  reverse: false             # positive steps turn the table the encoder's negative way
  min_pulse_us: 7.5          # STEP high time (TB6600 class: 5-7.5 us)
  dir_setup_us: 5            # DIR stable before the STEP edge
  enable_settle_ms: 5
  max_step_rate_hz: 20000
  max_rate_dps: 60           # the profile's limits (the paper's law peaks at 28.3 deg/s, 8.9 deg/s^2)
  max_accel_dps2: 60
  profile_gain_per_s: 2      # how fast the reference converges onto the law
  correction_gain_per_s: 0.5 # closed loop on the encoder: gentle, for smoothness
  correction_deadband_deg: 0.1
  max_correction_dps: 3
  stall_threshold_deg: 2     # commanded vs encoder apart by more than this ...
  stall_time_s: 0.3          # ... for this long: stop and report
  homing_rate_dps: 17
  homing_timeout_s: 30

table_b:
  step_line: 23
  dir_line: 24
  enable_line: 25
  enable_active_low: true
  dir_inverted: false
  steps_per_rev: 3200
  reverse: false
  min_pulse_us: 7.5
  dir_setup_us: 5
  enable_settle_ms: 5
  max_step_rate_hz: 20000
  max_rate_dps: 60
  max_accel_dps2: 60
  profile_gain_per_s: 2
  correction_gain_per_s: 0.5
  correction_deadband_deg: 0.1
  max_correction_dps: 3
  stall_threshold_deg: 2
  stall_time_s: 0.3
  homing_rate_dps: 17
  homing_timeout_s: 30
