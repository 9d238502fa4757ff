#pragma once
// One thread that runs the agents' storage work in order (sample appends, faults, experiment
// ends), so that no SQL from a WebSocket session runs on an I/O thread and the appends of one
// bench are applied in the order they arrived.

#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <thread>

namespace vvt::server {

class StorageWriter {
 public:
  StorageWriter() : work_(io_.get_executor()), thread_([this] { io_.run(); }) {}
  ~StorageWriter() { stop(); }
  StorageWriter(const StorageWriter&) = delete;
  StorageWriter& operator=(const StorageWriter&) = delete;

  // After stop() the work is dropped: nothing may outlive the sockets it refers to.
  template <class F>
  void post(F&& fn) {
    if (stopped_) return;
    boost::asio::post(io_, std::forward<F>(fn));
  }
  // Runs what was posted, then ends the thread. Idempotent.
  void stop() {
    stopped_ = true;
    work_.reset();
    if (thread_.joinable()) thread_.join();
  }

 private:
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  std::thread thread_;
  std::atomic<bool> stopped_{false};
};

}  // namespace vvt::server
