// twinspinctl record: subscribes to the daemon's samples and GNSS fixes (and Health, to tell
// "no daemon" from "a daemon that publishes no samples") and writes them with the Recorder
// until --duration seconds of sample time, Ctrl-C, or the end of the daemon's data.
#pragma once

#include <atomic>
#include <string>

#include "daemon/bus/domains.h"

namespace twinspin::ctl {

struct RecordOptions {
  std::string prefix;       // PREFIX.samples.csv, PREFIX.gnss.csv
  double duration_s = 0.0;  // of sample time; 0: until stopped or the data ends
  double timeout_s = 5.0;   // for the first sample, and the longest pause that is not an end
  bool progress = false;    // a progress line on stderr (a terminal)
};

/// Reads over UDP even where the daemon publishes over shared memory: iceoryx connects a new
/// subscriber when RouDi gets to it, and what was published before is gone (a recorder
/// started before a 500 Hz run missed its first samples, 1 run in 6 on a busy machine);
/// over UDP the daemon's writer resends what the reader has not acknowledged yet
/// (bus::kRecordedStreamQos keeps 1 s at 500 Hz).
/// Exit codes: 0 recorded, no sample lost; 1 samples lost (or out of order), or the daemon
/// publishes Health but no samples (publish.samples: false); 2 no daemon within timeout_s;
/// 3 the files cannot be written.
int record(const bus::BusOptions& o, const RecordOptions& r, const std::atomic<bool>& stop);

}  // namespace twinspin::ctl
