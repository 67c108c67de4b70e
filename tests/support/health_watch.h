// The daemon's Health as a test's subscriber on the data domain sees it.
#pragma once

#include "daemon/bus/domains.h"
#include "daemon/bus/messages.h"
#include "tests/support/eventually.h"

namespace twinspin::testing {

/// Subscribes at construction; until() waits for a matching Health.
struct HealthWatch {
  explicit HealthWatch(const bus::BusOptions& o)
      : data(o, false), reader(data.participant(), data.health, bus::kStreamQos) {}
  /// Waits for a Health that satisfies pred; the last one seen in `last`.
  template <class Pred>
  bool until(double timeout_s, Pred&& pred) {
    return eventually(timeout_s, [&] {
      bool ok = false;
      reader.take([&](const twinspin_bus_Health& h) {
        last = h;
        ok = ok || pred(h);
      });
      return ok;
    });
  }
  bus::DataDomain data;
  bus::Reader<twinspin_bus_Health> reader;
  twinspin_bus_Health last{};
};

}  // namespace twinspin::testing
