#include "cell_model/pinhole.h"

#include <cmath>
#include <stdexcept>

namespace cell_model
{

void PinholeIntrinsics::validate() const
{
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("intrinsics: width and height must be > 0");
  if (!(fx > 0.0 && fy > 0.0 && std::isfinite(fx) && std::isfinite(fy)))
    throw std::invalid_argument("intrinsics: fx and fy must be finite and > 0");
  if (!(std::isfinite(cx) && std::isfinite(cy)))
    throw std::invalid_argument("intrinsics: cx and cy must be finite");
}

}  // namespace cell_model
