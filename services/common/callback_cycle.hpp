#pragma once
// A node whose cycle runs on its cyclic reader's data callback (on the Fast DDS thread that
// received the sample, no hand-off to a waiting thread) shares the cycle's state with its
// main thread through one mutex. The callback runs the cycle only between start() and
// stop(): before, the node is still being built; after, it is being torn down. Samples that
// arrive meanwhile wait in the reader.
//
// Fast DDS holds the reader's lock during the callback, and the callback then waits for
// mutex(): a thread holding mutex() must not take from that reader. Only one reader of a node
// gets these callbacks, so taking from the node's other readers under mutex() is safe.

#include <functional>
#include <mutex>
#include <utility>

#include "pkm/dds/status.hpp"

namespace pkm::svc {

class CallbackCycle {
 public:
  /// The reader's callbacks: on each notification, `cycle` under the mutex while started.
  /// `cycle` is kept by the reader and called from a Fast DDS thread.
  dds::EndpointCallbacks callbacks(std::function<void()> cycle) {
    dds::EndpointCallbacks cb;
    cb.on_data_available = [this, cycle = std::move(cycle)] {
      std::lock_guard<std::mutex> lock(mutex_);
      if (running_) cycle();
    };
    return cb;
  }

  /// Lets the callback run; `first` runs under the mutex just before (the start-up work and
  /// what arrived while the node was being built).
  template <class F>
  void start(F&& first) {
    std::lock_guard<std::mutex> lock(mutex_);
    first();
    running_ = true;
  }

  /// From here on the callback does nothing.
  void stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }

  std::mutex& mutex() { return mutex_; }

 private:
  std::mutex mutex_;
  bool running_ = false;
};

}  // namespace pkm::svc
