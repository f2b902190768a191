// A field range check for the cores' validate() functions: throws std::invalid_argument naming the field, which
// the configuration reader reports as "parameter ~<name> ...".
#pragma once

#include <stdexcept>
#include <string>

namespace cell_model
{

inline void requireRange(double value, double lo, double hi, const std::string& name)
{
  if (!(value >= lo && value <= hi))
    throw std::invalid_argument(name + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not " +
                                std::to_string(value));
}

}  // namespace cell_model
