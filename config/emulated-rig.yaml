# twinspind on the emulated rig: the rig's code path without the rig. The MPU6050 and
# encoder drivers, the time alignment, the table controllers and step commands run as on
# the rig (sensors.backend / motor.backend: hardware); below them the register-level
# MPU6050 emulators, the encoder emulators and simulated tables on one virtual clock stand
# in for the kernel's I2C and GPIO, moved by the simulator's scenario (sim:).
#   twinspind --config config/emulated-rig.yaml
# Units are in the key names: _s seconds, _hz hertz, _deg degrees, _dps °/s.
# Every key is checked; `twinspind --check-config FILE` prints the resolved values.
sensors:
  backend: emulated             # sim | replay | hardware | emulated
motor:
  backend: emulated             # sim | none | hardware | emulated (hardware and emulated go with the same sensors.backend)
  rate_hz: 50                   # motor thread loop rate
tables:                         # the modulation laws (MODEL.md §1): the motor drives them, the simulator turns by them
  a:
    law: sine                   # sine | constant_rate | stopped
    amplitude_deg: 90           # phi = amplitude sin(2 pi t / period + phase)
    period_s: 20
    phase_deg: 0
    rate_dps: 0                 # constant_rate only
  b:
    law: sine
    amplitude_deg: 90
    period_s: 20
    phase_deg: 0
    rate_dps: 0
rig:                            # the drivers' settings (docs/hardware.md)
  hardware: hardware.yaml       # wiring, IMU settings, encoders, steppers, the tables' limits; relative to this file
  stall_retry_s: 10             # a stalled table is started again after this (0: it stays stopped)
  realtime_priority: 50         # SCHED_FIFO priority of the sensor thread on the rig (the emulated rig does not ask)
emulated:
  table_start_deg: [-20, -35]   # where the tables stand at the start (the encoder index is at 0: homing finds it)
  faults: []                    # e.g. [{name: imu_a_nack, from_s: 100, to_s: 110}]: imu_{a,b}_nack,
                                # imu_{a,b}_fifo_overflow, table_{a,b}_jammed, encoder_{a,b}_drops
sim:                            # the emulated rig's motion: the scenario, its errors, the clock and the end of the run
  time_scale: 1                 # 1 real time; 0 virtual clock, as fast as possible (same results); k: k x real time
  duration_s: 86400             # the daemon stops cleanly at the end of the simulated data
  rate_hz: 100                  # (the emulated rig samples at the MPU6050's rate, hardware.yaml sample_rate_div)
  seed: 1
  scenario: paper               # paper | still | turns | random (MODEL.md §10)
  still_s: 60                   # still at the start (levelling needs >= estimator.attitude.level_duration_s)
  heading_deg: 0                # true initial heading
  errors: true                  # Table 1 sensor errors (false: ideal sensors)
  # gyro_g_sensitivity_dpsg: 0.05 # the gyros' g-sensitivity J += G f (MODEL.md §11), sigma per entry, deg/s/g;
                                #   IMU B's time offset and the table ripple are the simulator's only (refused here)
  dropouts: []                  # (the simulator's; the emulated rig has emulated.faults)
  encoder_harmonics_a_deg: []   # (the simulator's; the emulated encoders are exact)
  encoder_harmonics_b_deg: []
  gnss_rate_hz: 0               # the emulated rig has no receiver of its own: fixes come over the bus
  gnss_velocity_sigma_mps: 0.1  # white velocity noise per component (also the fixes' reported sigma)
  gnss_position_sigma_m: 2      # horizontal position error per axis (wanders over 60 s)
  gnss_outages_s: []            # e.g. [[300, 360]]: no fixes from 300 s to 360 s
  gnss_outlier_probability: 0   # per fix: a large error in one fix (the estimator's gate rejects it)
estimator:                      # the keys of config/estimator.yaml
  filter:
    rig_errors: true            # the gyros' g-sensitivity and IMU B's time offset (MODEL.md §11); false: the thesis' 27 states
  bank:
    size: 16                    # the adaptive grid bank over theta (MODEL.md §7, docs/bank.md)
    forgetting_time_s: 900      # let theta^ follow a change (temperature) within ~15 min
  attitude:
    level_duration_s: 10
  site:
    latitude_deg: 59.94
    height_m: 0
    heading_deg: 0              # the given heading for levelling (no magnetometer)
publish:
  attitude_hz: 100
  estimates_hz: 10
  health_hz: 1
  samples: true                 # every synchronised sample on <prefix>samples
  start_after_readers: 0        # the sensors start once the data topics have this many readers in all (0: at once)
dds:
  domain_id: 0                  # data topics
  command_domain_id: 1          # Command, CommandReply, GnssFix: never over shared memory, secured
  topic_prefix: twinspin/
  shared_memory: auto           # auto: when RouDi runs (else UDP, with a warning) | on | off
  interface: lo                 # loopback only; "" lets Cyclone choose
  multicast: false
  peers: [127.0.0.1]
  security:                     # DDS Security on the command domain: only the certified twinspinctl commands
    enabled: true               # false: any local process may command the daemon and feed it GNSS fixes
    dir: dds-certs              # made by tools/make-dds-certs.sh DIR; relative to this file's directory
    # The files in dir (or absolute paths): identity_ca: ca.pem, permissions_ca: ca.pem,
    # governance: governance.p7s; twinspind's certificate: twinspind.pem, private_key:
    # twinspind_key.pem, permissions: twinspind_permissions.p7s; twinspinctl's
    # ctl_certificate: twinspinctl.pem, ctl_private_key: twinspinctl_key.pem,
    # ctl_permissions: twinspinctl_permissions.p7s
commands:
  rate_hz: 5                    # commands/s per client, sustained; beyond: refused "rate limit", not run
  burst: 20                     # commands a client may send at once
  remembered: 256               # replies kept: a repeated request id is answered again, not run again
gnss_input:                     # bounds on the GnssFix messages of the command domain
  max_future_s: 0.05            # a fix stamped this far after the daemon's clock is refused (counted)
  max_age_s: 1                  # a fix older than this on arrival is refused (counted)
  max_speed_mps: 100            # |velocity| above this is refused (counted)
logging:
  level: info                   # trace | debug | info | warn | error
  file: ""                      # "" = stderr (the journal under systemd)
threads:
  sample_queue: 1024            # sensor -> fusion queue, samples (oldest dropped when full)
  bank: 1                       # threads stepping the grid bank's filters, the fusion thread's included (1..32)
  watchdog_stall_s: 2           # a thread without progress this long withholds WATCHDOG=1
modes:
  gnss_timeout_s: 2             # gnss_aided needs a fix at most this old
  still_rate_dps: 0.5           # alignment and calibration are refused while the body turns faster
calibration:
  encoders:                     # `twinspinctl calibrate encoders` (MODEL.md §9): vehicle still, tables at a constant rate
    duration_s: 600             # 10..7200; duration x rate must give >= 5 revolutions
    rate_dps: 36                # both tables, 1..360 deg/s
    harmonics: 4                # harmonics fitted per encoder, 1..8
    trend_degree: 6             # degree of the slow gyro trend (bias drift) in the fit, 0..10
    rate_tolerance: 0.1         # the run counts once both tables are within this fraction of the rate (1 s means)
state:                          # what the filter learnt, kept across restarts (daemon/README.md, "State file")
  enabled: true
  file: ""                      # "" = $STATE_DIRECTORY/learned.yaml (systemd StateDirectory=), else /var/lib/twinspin/learned.yaml if that exists
  save_interval_s: 600          # s of sample time between saves; one more at shutdown
  max_age_h: 168                # an older file is ignored (the filters start from Table 1)
  rig_id: ""                    # "" = a hash of the rig's configuration; else e.g. the rig's serial
