# twinspind on the rig simulator: the embedded default (twinspind without --config).
# Units are in the key names: _s seconds, _hz hertz, _deg degrees, _dps °/s.
# Every key is checked; `twinspind --check-config FILE` prints the resolved values.
sensors:
  backend: sim                  # sim | replay | hardware (issue 6)
motor:
  backend: sim                  # sim | none | hardware (issue 6)
  rate_hz: 50                   # motor thread loop rate
sim:
  time_scale: 1                 # 1 real time; 0 virtual clock, as fast as possible (same results); k: k x real time
  duration_s: 86400             # the daemon stops cleanly at the end of the simulated data
  rate_hz: 100                  # sensor sample rate, 100..1000 Hz
  seed: 1
  scenario: paper               # paper | still | turns | random (MODEL.md §10)
  still_s: 60                   # still at the start (levelling needs >= estimator.attitude.level_duration_s)
  heading_deg: 0                # true initial heading
  errors: true                  # Table 1 sensor errors (false: ideal sensors)
  dropouts: []                  # e.g. [{imu: a, from_s: 120, duration_s: 10}]: IMU reported missing
estimator:                      # the keys of config/estimator.yaml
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
dds:
  domain_id: 0                  # data topics
  command_domain_id: 1          # Command / CommandReply, never over shared memory
  topic_prefix: twinspin/
  shared_memory: auto           # auto: when RouDi runs (else UDP, with a warning) | on | off
  interface: lo                 # loopback only; "" lets Cyclone choose
  multicast: false
  peers: [127.0.0.1]
logging:
  level: info                   # trace | debug | info | warn | error
  file: ""                      # "" = stderr (the journal under systemd)
threads:
  sample_queue: 1024            # sensor -> fusion queue, samples (oldest dropped when full)
  watchdog_stall_s: 2           # a thread without progress this long withholds WATCHDOG=1
modes:
  gnss_timeout_s: 2             # gnss_aided needs a fix at most this old
  still_rate_dps: 0.5           # alignment is refused while the body turns faster
