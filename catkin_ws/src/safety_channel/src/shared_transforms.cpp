#include "safety_channel/checked_tf_listener.h"

namespace safety_channel
{

std::shared_ptr<SharedTransforms> SharedTransforms::get()
{
  static std::mutex mutex;
  static std::weak_ptr<SharedTransforms> current;
  std::lock_guard<std::mutex> lock(mutex);
  std::shared_ptr<SharedTransforms> shared = current.lock();
  if (!shared)
  {
    shared = std::make_shared<SharedTransforms>();
    current = shared;
  }
  return shared;
}

}  // namespace safety_channel
