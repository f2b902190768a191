// StampOrder: a bag's order back into stamp order, within the window, against a sort.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tuple>
#include <vector>

#include "cell_sim/stamp_order.h"

using cell_sim::StampOrder;

namespace
{

struct Message
{
  double recorded_s, stamp_s;
  int id;
};

/// Plays `messages` (in the bag's order) through a StampOrder the way the player does: push one,
/// release whatever is ready, and at the end everything.
std::vector<int> play(const std::vector<Message>& messages, double window_s, std::size_t* late = nullptr)
{
  StampOrder<int> order(window_s);
  std::vector<int> out;
  for (const Message& m : messages)
  {
    order.push(m.recorded_s, m.stamp_s, m.id);
    while (order.ready(false))
      out.push_back(order.pop().second);
  }
  while (order.ready(true))
    out.push_back(order.pop().second);
  if (late)
    *late = order.late();
  return out;
}

}  // namespace

TEST(StampOrder, FramesRecordedAfterTheirJointStatesComeBackInStampOrder)
{
  // Joint states at 200 Hz recorded as they are stamped; depth frames at 30 Hz of two cameras,
  // recorded 10-40 ms after their stamp (rendering and transport), one scanner's scans 0-20 ms.
  std::mt19937 random(3);
  std::uniform_real_distribution<double> frame_delay(0.010, 0.040), scan_delay(0.0, 0.020);
  std::vector<Message> messages;
  int id = 0;
  for (int k = 0; k < 2000; ++k)
    messages.push_back({ k * 0.005, k * 0.005, id++ });
  for (int camera = 0; camera < 2; ++camera)
    for (int k = 0; k < 300; ++k)
    {
      const double stamp = 0.001 + camera * 0.008 + k / 30.0;
      messages.push_back({ stamp + frame_delay(random), stamp, id++ });
    }
  for (int k = 0; k < 330; ++k)
  {
    const double stamp = 0.002 + k * 0.03;
    messages.push_back({ stamp + scan_delay(random), stamp, id++ });
  }
  std::stable_sort(messages.begin(), messages.end(), [](const Message& a, const Message& b) { return a.recorded_s < b.recorded_s; });

  std::vector<Message> by_stamp = messages;  // the reference: a stable sort by stamp of the whole bag
  std::stable_sort(by_stamp.begin(), by_stamp.end(), [](const Message& a, const Message& b) { return a.stamp_s < b.stamp_s; });
  std::vector<int> expected;
  for (const Message& m : by_stamp)
    expected.push_back(m.id);

  std::size_t late = 0;
  EXPECT_EQ(play(messages, 0.05, &late), expected);
  EXPECT_EQ(late, 0u);
  // The bag's own order is not the stamps' (else this test would prove nothing).
  std::vector<int> bag_order;
  for (const Message& m : messages)
    bag_order.push_back(m.id);
  EXPECT_NE(bag_order, expected);
}

TEST(StampOrder, AWindowTooNarrowCountsTheLateOnesAndLosesNothing)
{
  const std::vector<Message> messages{ { 0.00, 0.00, 0 }, { 0.01, 0.01, 1 }, { 0.10, 0.10, 2 }, { 0.11, 0.02, 3 }, { 0.12, 0.12, 4 } };
  std::size_t late = 0;
  const std::vector<int> out = play(messages, 0.0, &late);
  EXPECT_EQ(late, 1u);  // stamp 0.02 came after 0.10 had been released
  std::vector<int> sorted = out;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<int>{ 0, 1, 2, 3, 4 }));
  EXPECT_EQ(play(messages, 0.1, &late), (std::vector<int>{ 0, 1, 3, 2, 4 }));
  EXPECT_EQ(late, 0u);
}

TEST(StampOrder, EqualStampsKeepTheBagsOrderAndANegativeWindowIsRefused)
{
  const std::vector<Message> messages{ { 0.0, 1.0, 0 }, { 0.0, 1.0, 1 }, { 0.0, 0.5, 2 }, { 0.0, 1.0, 3 } };
  EXPECT_EQ(play(messages, 1.0), (std::vector<int>{ 2, 0, 1, 3 }));
  EXPECT_THROW(StampOrder<int>(-0.1), std::invalid_argument);
  StampOrder<int> empty(0.1);
  EXPECT_FALSE(empty.ready(true));
  EXPECT_THROW(empty.pop(), std::logic_error);
}
