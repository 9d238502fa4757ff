#pragma once
// Marks the listener's I/O threads. The store refuses to run SQL on them: a query there would stall
// every connection the thread serves, so handlers and authentication run on the request pool.

namespace vvt::server {

// For its lifetime, the calling thread counts as an I/O thread.
class IoThreadMark {
 public:
  IoThreadMark();
  ~IoThreadMark();
  IoThreadMark(const IoThreadMark&) = delete;
  IoThreadMark& operator=(const IoThreadMark&) = delete;
};

bool on_io_thread();

}  // namespace vvt::server
