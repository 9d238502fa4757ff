#include "io_thread.hpp"

namespace vvt::server {

namespace {
thread_local bool t_on_io_thread = false;
}

IoThreadMark::IoThreadMark() {
  t_on_io_thread = true;
}
IoThreadMark::~IoThreadMark() {
  t_on_io_thread = false;
}
bool on_io_thread() {
  return t_on_io_thread;
}

}  // namespace vvt::server
