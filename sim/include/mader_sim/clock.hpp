// The shared simulation clock (docs/design.md#time): t = (CLOCK_REALTIME - epoch) * rate.
// Every process of a run gets the same epoch and rate from the launcher; rate < 1 runs the
// world in slow motion. A per-process offset (fault experiments) shifts what this process
// believes the time is.
#pragma once

#include <errno.h>
#include <time.h>

#include <cmath>
#include <string>

namespace mader::sim {

class SimClock {
 public:
  SimClock() = default;
  SimClock(double epoch_s, double rate, double offset_s = 0.0)
      : epoch_(epoch_s), rate_(rate), offset_(offset_s) {}

  static double realtimeNow() {
    timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  // Simulation time now (s).
  double now() const { return (realtimeNow() - epoch_) * rate_ + offset_; }
  // Sleeps until simulation time t (returns at once if it has passed).
  void sleepUntil(double t) const {
    const double real = epoch_ + (t - offset_) / rate_;
    timespec ts;
    ts.tv_sec = static_cast<time_t>(std::floor(real));
    ts.tv_nsec = static_cast<long>((real - std::floor(real)) * 1e9);
    while (clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  // Sleeps for a simulation duration.
  void sleepFor(double dt) const { sleepUntil(now() + dt); }
  double rate() const { return rate_; }
  double epoch() const { return epoch_; }
  // Converts a wall-clock duration (s) of computation into simulation seconds.
  double toSim(double wall_s) const { return wall_s * rate_; }

  // Empty when usable: finite epoch, rate in (0, 100], finite offset.
  std::string validate() const {
    if (!std::isfinite(epoch_)) return "clock epoch must be finite";
    if (!std::isfinite(rate_) || rate_ <= 0.0 || rate_ > 100.0) return "clock rate must be in (0, 100]";
    if (!std::isfinite(offset_)) return "clock offset must be finite";
    return {};
  }

 private:
  double epoch_ = 0.0;
  double rate_ = 1.0;
  double offset_ = 0.0;
};

// The clock of a process from its command line: an epoch of 0 (not given) means now. Returns
// SimClock::validate()'s message (empty when usable).
inline std::string resolveClock(double* epoch, double rate, double offset = 0.0) {
  if (*epoch == 0.0) *epoch = SimClock::realtimeNow();
  return SimClock(*epoch, rate, offset).validate();
}

}  // namespace mader::sim
