// Numbers in the reasons and log lines every package writes: one format, one place.
#pragma once

#include <cstdio>
#include <string>

namespace cell_model
{

/// v with 3 decimals ("0.153"): metres to the millimetre, seconds to the millisecond.
inline std::string fixed3(double v)
{
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.3f", v);
  return buf;
}

}  // namespace cell_model
