// A recording's messages back in the order of their stamps, ROS-free.
//
// A bag holds messages in the order the recorder received them: a depth frame rendered and sent
// after the joint states of its instant lies behind them, one scanner's scans behind the other's.
// A player that stands in for the sensors sends them in the order of their stamps, each at its
// stamp's time. StampOrder takes the messages in the bag's order and gives them back in stamp
// order, on the promise that no stamp lags its message's place in the bag by more than a window.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <queue>
#include <stdexcept>
#include <utility>
#include <vector>

namespace cell_sim
{

template <class T>
class StampOrder
{
public:
  /// `window_s` (>= 0): how far a message's stamp may lie behind the time it was recorded at.
  explicit StampOrder(double window_s) : window_s_(window_s)
  {
    if (!(window_s >= 0.0))
      throw std::invalid_argument("stamp order: the window must be >= 0 s");
  }

  /// A message recorded at `recorded_s` with the stamp `stamp_s`, in the bag's order.
  void push(double recorded_s, double stamp_s, T item)
  {
    if (stamp_s < released_up_to_)
      ++late_;  // beyond the window: released next, out of order
    heap_.push(Entry{ stamp_s, next_sequence_++, std::move(item) });
    recorded_up_to_ = std::max(recorded_up_to_, recorded_s);
  }

  /// Whether the earliest stamp held can no longer be preceded: everything still to come was
  /// recorded later, so its stamp is at least `recorded - window` (or the stream has ended).
  bool ready(bool ended) const
  {
    return !heap_.empty() && (ended || heap_.top().stamp_s <= recorded_up_to_ - window_s_);
  }

  /// The held message with the earliest stamp (ties in the bag's order), and its stamp.
  std::pair<double, T> pop()
  {
    if (heap_.empty())
      throw std::logic_error("stamp order: pop() with nothing held");
    Entry top = heap_.top();
    heap_.pop();
    released_up_to_ = std::max(released_up_to_, top.stamp_s);
    return { top.stamp_s, std::move(top.item) };
  }

  std::size_t size() const { return heap_.size(); }
  /// Messages whose stamp came after a later one had been released (they lagged beyond the window).
  std::size_t late() const { return late_; }

private:
  struct Entry
  {
    double stamp_s;
    std::uint64_t sequence;
    T item;
    bool operator<(const Entry& other) const  // a max-heap: the earliest stamp on top
    {
      return stamp_s != other.stamp_s ? stamp_s > other.stamp_s : sequence > other.sequence;
    }
  };
  double window_s_;
  std::priority_queue<Entry> heap_;
  std::uint64_t next_sequence_ = 0;
  double recorded_up_to_ = -1e300, released_up_to_ = -1e300;
  std::size_t late_ = 0;
};

}  // namespace cell_sim
