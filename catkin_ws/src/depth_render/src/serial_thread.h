// A thread of its own that runs the callables handed to it one at a time, in arrival order.
// The renderer needs it because an OSMesa context is current on one thread only, while its
// callers live on any thread.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <type_traits>

namespace depth_render
{

class SerialThread
{
public:
  SerialThread() : thread_([this] { runQueue(); }) {}

  /// Runs what is still queued, then joins.
  ~SerialThread()
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

  SerialThread(const SerialThread&) = delete;
  SerialThread& operator=(const SerialThread&) = delete;

  /// Runs `work` on the thread, blocks until it is done and returns its result or rethrows its
  /// exception. Must not be called from `work` itself (it would wait for itself).
  template <class Work>
  std::invoke_result_t<Work&> call(Work&& work)
  {
    std::packaged_task<std::invoke_result_t<Work&>()> task(std::ref(work));
    auto result = task.get_future();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // The task lives on this caller's stack: the caller waits below until it has run.
      queue_.emplace_back([&task] { task(); });
    }
    wake_.notify_one();
    return result.get();
  }

private:
  void runQueue()
  {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;)
    {
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty())
        return;  // stopping, and nothing left
      std::function<void()> next = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      next();  // a packaged_task: it keeps any exception for its caller
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> queue_;
  bool stopping_ = false;
  std::thread thread_;  // last: it starts after the members it uses exist
};

}  // namespace depth_render
