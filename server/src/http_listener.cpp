#include "http_listener.hpp"

#include <sys/resource.h>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "application.hpp"
#include "connection_gate.hpp"
#include "http_session.hpp"
#include "io_thread.hpp"

namespace vvt::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {

// Threads for the offloaded routes (CSV import and export, Bode, validation of models and
// controllers entered by hand).
constexpr int kComputeThreads = 2;
// Threads for admission and the other handlers: short SQL, so as many as the store's readers
// (a handler that waits for the writer leaves the others their reader).
constexpr int kRequestThreads = Store::kDefaultReaders;
// File descriptors kept back from the connection cap for the database, logs and the like.
constexpr int kReservedDescriptors = 64;
constexpr auto kAcceptBackoffFirst = std::chrono::milliseconds(10);
constexpr auto kAcceptBackoffMax = std::chrono::milliseconds(1000);

int connection_cap(int configured) {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return configured;
  const auto usable = static_cast<long long>(limit.rlim_cur) - kReservedDescriptors;
  return static_cast<int>(std::clamp<long long>(usable, 1, configured));
}

}  // namespace

struct HttpListener::Impl {
  Impl(Application& a, const ServerConfig& config)
      : app(a),
        acceptor(ioc),
        backoff_timer(ioc),
        gate(std::make_shared<ConnectionGate>(connection_cap(config.max_connections),
                                              config.max_connections_per_client)) {}

  void accept() {
    acceptor.async_accept(asio::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (ec) {
        if (ec == asio::error::operation_aborted || !acceptor.is_open()) return;
        // Out of descriptors (EMFILE/ENFILE), buffers, ...: retrying at once would spin. Wait,
        // doubling the pause while the error lasts.
        backoff =
            backoff.count() == 0 ? kAcceptBackoffFirst : std::min(backoff * 2, kAcceptBackoffMax);
        backoff_timer.expires_after(backoff);
        backoff_timer.async_wait([this](beast::error_code timer_ec) {
          if (!timer_ec) accept();
        });
        return;
      }
      backoff = {};
      beast::error_code peer_ec;
      const auto peer = socket.remote_endpoint(peer_ec);
      const std::string client = peer_ec ? std::string("unknown") : peer.address().to_string();
      auto ticket = gate->enter(client);
      const bool admitted = ticket != nullptr;
      auto session = std::make_shared<HttpSession>(std::move(socket), app, requests, compute,
                                                   client, std::move(ticket));
      if (admitted) {
        session->start();
      } else {
        session->refuse_busy();
      }
      accept();
    });
  }

  Application& app;
  asio::io_context ioc;
  tcp::acceptor acceptor;
  asio::steady_timer backoff_timer;
  std::chrono::milliseconds backoff{0};
  std::shared_ptr<ConnectionGate> gate;
  // Runs the offloaded routes (Route::offload). Declared after ioc so that it is joined first:
  // its tasks post their answers to sockets of ioc.
  asio::thread_pool compute{kComputeThreads};
  asio::thread_pool requests{kRequestThreads};
};

HttpListener::HttpListener(Application& app, const ServerConfig& config)
    : impl_(std::make_unique<Impl>(app, config)) {
  const std::string& bind = config.bind;
  const int port = config.port;
  const auto address = asio::ip::make_address(bind);
  tcp::endpoint endpoint(address, static_cast<unsigned short>(port));
  impl_->acceptor.open(endpoint.protocol());
  impl_->acceptor.set_option(asio::socket_base::reuse_address(true));
  impl_->acceptor.bind(endpoint);
  impl_->acceptor.listen(asio::socket_base::max_listen_connections);
}

HttpListener::~HttpListener() = default;

int HttpListener::port() const {
  return impl_->acceptor.local_endpoint().port();
}

void HttpListener::run(int io_threads, std::function<void()> on_signal) {
  // Keeps run() going after the acceptor closes, until stop() releases it.
  auto guard = asio::make_work_guard(impl_->ioc);
  std::thread shutdown;
  asio::signal_set signals(impl_->ioc, SIGINT, SIGTERM);
  signals.async_wait([this, on_signal, &shutdown](beast::error_code ec, int) {
    if (ec) return;
    beast::error_code ignored;
    impl_->acceptor.close(ignored);  // stop accepting first
    // The callback may block (waiting for running jobs): run it off the I/O threads, which keep
    // serving open connections meanwhile.
    shutdown = std::thread([this, on_signal] {
      if (on_signal) on_signal();
      stop();
    });
  });
  impl_->accept();
  std::vector<std::thread> threads;
  const auto run_io = [this] {
    const IoThreadMark mark;
    impl_->ioc.run();
  };
  for (int i = 1; i < io_threads; ++i) threads.emplace_back(run_io);
  run_io();
  for (auto& t : threads) t.join();
  if (shutdown.joinable()) shutdown.join();
}

void HttpListener::stop() {
  asio::post(impl_->ioc, [this] {
    beast::error_code ignored;
    impl_->acceptor.close(ignored);
    impl_->ioc.stop();
  });
}

}  // namespace vvt::server
