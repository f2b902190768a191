// A thread of its own that works on the newest job handed to it: a job posted while another waits
// replaces it (only the latest matters: a calibration check of the newest frame, the override the
// controller should have now). The work never runs on the poster's thread, so a slow job (a
// check, a network call) never holds up a callback. An exception from the work goes to the
// error handler, never out of the thread. With a niceness > 0 the thread yields to the rest of the
// process (a calibration check must never hold up the safety path's watchdogs on a loaded
// machine). ROS-free, header-only (Linux: setpriority on the thread).
#pragma once

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace cell_model
{

template <class Job>
class LatestJobWorker
{
public:
  using Work = std::function<void(Job&)>;
  using Error = std::function<void(const std::string& what)>;

  /// nice: the thread's niceness (0: the process's; 1..19: yields to the others).
  LatestJobWorker(Work work, Error error, int nice = 0)
    : work_(std::move(work)), error_(std::move(error)), nice_(nice), thread_([this] { loop(); })
  {
  }
  ~LatestJobWorker()
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  LatestJobWorker(const LatestJobWorker&) = delete;
  LatestJobWorker& operator=(const LatestJobWorker&) = delete;

  /// Hands on a job, replacing one still waiting (not one being worked on).
  void post(Job job)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_ = std::move(job);
    }
    cv_.notify_one();
  }
  /// A job waiting or being worked on.
  bool busy() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return pending_.has_value() || working_;
  }

private:
  void loop()
  {
    if (nice_ != 0 && setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), nice_) != 0)
      error_("cannot set the worker thread's niceness to " + std::to_string(nice_));
    for (;;)
    {
      Job job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return stop_ || pending_.has_value(); });
        if (stop_)
          return;
        job = std::move(*pending_);
        pending_.reset();
        working_ = true;
      }
      try
      {
        work_(job);
      }
      catch (const std::exception& e)
      {
        error_(e.what());
      }
      catch (...)
      {
        error_("unknown exception");
      }
      std::lock_guard<std::mutex> lock(mutex_);
      working_ = false;
    }
  }

  Work work_;
  Error error_;
  int nice_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<Job> pending_;
  bool working_ = false, stop_ = false;
  std::thread thread_;  // last: started once everything above is set up
};

}  // namespace cell_model
