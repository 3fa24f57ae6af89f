// The simulation clock is mader_sim/clock.hpp (sim::SimClock); this header keeps the older
// spelling (dds::SimClock) while the monitor's process still uses it.
#pragma once

#include "mader_sim/clock.hpp"

namespace mader::dds {
using sim::resolveClock;
using sim::SimClock;
}  // namespace mader::dds
