// LatestJobWorker: the newest job replaces one still waiting, work runs off the poster's thread,
// an exception reaches the error handler and the worker goes on, the destructor joins.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "cell_model/latest_job_worker.h"

using cell_model::LatestJobWorker;

namespace
{

template <class F>
bool eventually(F f)
{
  for (int i = 0; i < 2000 && !f(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return f();
}

}  // namespace

TEST(LatestJobWorker, ANewerJobReplacesOneStillWaiting)
{
  std::mutex m;
  std::vector<int> done;
  std::atomic<bool> release{ false }, started{ false };
  std::thread::id worker_thread;
  {
    LatestJobWorker<int> w(
        [&](int& job) {
          started = started || job == 1;
          while (job == 1 && !release)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
          std::lock_guard<std::mutex> lock(m);
          done.push_back(job);
          worker_thread = std::this_thread::get_id();
        },
        [](const std::string&) {});
    w.post(1);  // taken at once, held until released
    ASSERT_TRUE(eventually([&] { return started.load(); }));
    EXPECT_TRUE(w.busy());
    w.post(2);
    w.post(3);  // replaces 2, still waiting
    release = true;
    ASSERT_TRUE(eventually([&] {
      std::lock_guard<std::mutex> lock(m);
      return done.size() == 2;
    }));
    ASSERT_TRUE(eventually([&] { return !w.busy(); }));
  }
  EXPECT_EQ(done, (std::vector<int>{ 1, 3 }));
  EXPECT_NE(worker_thread, std::this_thread::get_id());
}

TEST(LatestJobWorker, RunsAtTheNicenessGiven)
{
  std::atomic<int> seen{ -100 };
  LatestJobWorker<int> w([&](int&) { seen = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid))); },
                         [](const std::string&) {}, 10);
  w.post(1);
  ASSERT_TRUE(eventually([&] { return seen != -100; }));
  EXPECT_EQ(seen, 10) << "the niceness is the thread's own, absolute";
}

TEST(LatestJobWorker, AnExceptionReachesTheErrorHandlerAndTheWorkerGoesOn)
{
  std::mutex m;
  std::vector<std::string> errors;
  std::atomic<int> ok{ 0 };
  LatestJobWorker<int> w(
      [&](int& job) {
        if (job < 0)
          throw std::runtime_error("bad job " + std::to_string(job));
        ++ok;
      },
      [&](const std::string& what) {
        std::lock_guard<std::mutex> lock(m);
        errors.push_back(what);
      });
  w.post(-1);
  ASSERT_TRUE(eventually([&] {
    std::lock_guard<std::mutex> lock(m);
    return errors.size() == 1;
  }));
  w.post(5);
  ASSERT_TRUE(eventually([&] { return ok == 1; }));
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(errors.front(), "bad job -1");
}
