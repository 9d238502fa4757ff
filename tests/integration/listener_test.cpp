// The listener against a real vvt-server process over loopback sockets: requests refused from
// their header alone (the body is never read), connection caps, and /health latency beside idle
// and slowloris connections. (The accept back-off on EMFILE has no test here: under UBSan the
// server aborts once out of descriptors, because UBSan's vptr check needs a pipe to probe memory.)

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "agent_process.hpp"
#include "experiment_fixture.hpp"
#include "raw_http.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using Clock = std::chrono::steady_clock;

// A connected loopback socket with a receive timeout; -1 if the connection failed.
int connect_to(int port, int timeout_s = 10) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{timeout_s, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

bool send_all(int fd, const std::string& data) {
  size_t sent = 0;
  while (sent < data.size()) {
    const auto n = send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

// Reads until the response header is complete (or the timeout); returns the header text.
std::string read_head(int fd) {
  std::string data;
  char buffer[4096];
  while (data.find("\r\n\r\n") == std::string::npos) {
    const auto n = recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    data.append(buffer, static_cast<size_t>(n));
  }
  return data.substr(0, data.find("\r\n\r\n"));
}

int status_of(const std::string& head) {
  return head.rfind("HTTP/1.1 ", 0) == 0 ? std::stoi(head.substr(9, 3)) : 0;
}

long rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

class Listener : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = temp_dir(); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string db() const { return (dir_ / "listener.db").string(); }
  std::filesystem::path dir_;
};

TEST_F(Listener, UnauthenticatedUploadIsRefusedBeforeItsBodyIsRead) {
  ServerProcess server(db());
  const long rss_before = rss_kib(server.pid());
  const int fd = connect_to(server.port(), 5);
  ASSERT_GE(fd, 0);
  const auto started = Clock::now();
  // A 60 MiB upload announced without credentials; none of the body is sent yet.
  ASSERT_TRUE(send_all(fd,
                       "POST /api/v1/experiments HTTP/1.1\r\nHost: x\r\nContent-Type: text/csv\r\n"
                       "Content-Length: 62914560\r\n\r\n"));
  const std::string head = read_head(fd);
  EXPECT_EQ(status_of(head), 401) << head;
  EXPECT_LT(Clock::now() - started, std::chrono::seconds(3)) << "the answer waited for the body";
  EXPECT_NE(head.find("Connection: close"), std::string::npos) << head;
  // The client sends body bytes anyway: the server discards a few MiB, then hangs up.
  const std::string chunk(1 << 20, 'x');
  int sent_mib = 0;
  while (sent_mib < 60 && send_all(fd, chunk)) ++sent_mib;
  close(fd);
  EXPECT_LT(sent_mib, 60) << "the server kept reading the refused body";
  const long rss_after = rss_kib(server.pid());
  EXPECT_LT(rss_after - rss_before, 16 * 1024) << rss_before << " KiB -> " << rss_after << " KiB";
  EXPECT_EQ(server.client().get("/api/v1/health").status, 200);
}

TEST_F(Listener, JsonRouteRefusesABodyOverItsLimitFromTheHeader) {
  ServerProcess server(db());
  const int fd = connect_to(server.port(), 5);
  ASSERT_GE(fd, 0);
  ASSERT_TRUE(send_all(fd, "POST /api/v1/families HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                               kAdminToken +
                               "\r\nContent-Type: application/json\r\n"
                               "X-Request-Id: too-big-1\r\n"
                               "Content-Length: 2097152\r\n\r\n"));
  const std::string head = read_head(fd);
  close(fd);
  EXPECT_EQ(status_of(head), 413) << head;
  // Refused by the session itself, and still answered like every problem.
  EXPECT_NE(head.find("X-Request-Id: too-big-1"), std::string::npos) << head;
  // The same size is fine where the route takes bulk uploads (an experiment CSV, 64 MiB).
  const auto csv = raw_http(
      server.port(), "POST /api/v1/experiments HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                         kAdminToken +
                         "\r\nContent-Type: text/csv\r\nConnection: close\r\n"
                         "Content-Length: 2097152\r\n\r\n" +
                         std::string(2097152, 'x'));
  EXPECT_EQ(csv.status, 400) << csv.head << csv.body;  // read, then refused as a CSV
}

TEST_F(Listener, ExpectContinueGetsA100BeforeTheBody) {
  ServerProcess server(db());
  const int fd = connect_to(server.port(), 5);
  ASSERT_GE(fd, 0);
  const std::string body = R"({"name":"continue"})";
  ASSERT_TRUE(send_all(fd, "POST /api/v1/families HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                               kAdminToken +
                               "\r\nContent-Type: application/json\r\nExpect: 100-continue\r\n"
                               "Content-Length: " +
                               std::to_string(body.size()) + "\r\n\r\n"));
  EXPECT_EQ(status_of(read_head(fd)), 100);
  ASSERT_TRUE(send_all(fd, body));
  EXPECT_EQ(status_of(read_head(fd)), 201);
  close(fd);
}

TEST_F(Listener, ConnectionsPastTheCapGet503WithRetryAfter) {
  ServerProcess server(db(), {}, {"--max-connections-per-client", "4"});
  std::vector<int> idle;
  for (int i = 0; i < 4; ++i) idle.push_back(connect_to(server.port()));
  for (int fd : idle) ASSERT_GE(fd, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // all four accepted
  const auto refused = raw_http(server.port(), "GET /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(refused.status, 503) << refused.head;
  EXPECT_NE(refused.head.find("Retry-After: 1"), std::string::npos) << refused.head;
  EXPECT_NE(refused.head.find("X-Request-Id: "), std::string::npos) << refused.head;
  EXPECT_NE(refused.body.find("\"request_id\""), std::string::npos) << refused.body;
  // A closed connection gives its place back.
  close(idle.back());
  idle.pop_back();
  int status = 0;
  for (int attempt = 0; attempt < 50 && status != 200; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    status = raw_http(server.port(),
                      "GET /api/v1/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
                 .status;
  }
  EXPECT_EQ(status, 200);
  for (int fd : idle) close(fd);
}

// An upgraded WebSocket (an agent's link, a stream subscriber) keeps its place under the caps for
// its whole life and gives it back when it closes.
TEST_F(Listener, WebSocketsHoldTheirConnectionSlotUntilTheyClose) {
  ServerProcess server(db(), {}, {"--max-connections-per-client", "2"});
  std::vector<std::string> tickets;
  std::string agent_token;
  {
    auto c = server.client();  // one slot while it lives
    for (int i = 0; i < 2; ++i) {
      auto t = c.post_json("/api/v1/stream/tickets", nlohmann::json::object());
      ASSERT_EQ(t.status, 201) << t.body;
      tickets.push_back(t.json()["url"]);
    }
    auto b = c.post_json("/api/v1/benches", {{"name", "gate"}});
    ASSERT_EQ(b.status, 201) << b.body;
    agent_token = b.json()["agent_token"];
  }
  auto health = [&] {
    return raw_http(server.port(),
                    "GET /api/v1/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  };
  // A probe's own connection holds a slot until the server has seen it close, which can be just
  // after its answer arrived: a refused upgrade is retried, as the real agent and browser do.
  auto upgrade = [&](const std::string& token, const std::string& target) {
    std::unique_ptr<RawAgentSocket> socket;
    EXPECT_TRUE(wait_until(
        [&] {
          try {
            socket = std::make_unique<RawAgentSocket>(server.port(), token, target);
            return true;
          } catch (const std::exception&) {
            return false;
          }
        },
        std::chrono::seconds(10)));
    return socket;
  };
  // The HTTP client's connection has closed once a request gets through again.
  ASSERT_TRUE(wait_until([&] { return health().status == 200; }, std::chrono::seconds(10)));
  auto first = upgrade("", tickets[0]);
  ASSERT_TRUE(first);
  first->send_text(R"({"type":"subscribe","benches":[1]})");
  auto second = upgrade("", tickets[1]);
  ASSERT_TRUE(second);
  second->send_text(R"({"type":"subscribe","benches":[1]})");
  ASSERT_EQ(first->receive_type("bench_status").value("type", ""), "bench_status");
  ASSERT_EQ(second->receive_type("bench_status").value("type", ""), "bench_status");
  auto refused = health();
  EXPECT_EQ(refused.status, 503) << refused.head;
  EXPECT_NE(refused.head.find("Retry-After: 1"), std::string::npos) << refused.head;
  // A stream that closes gives its slot back; an agent's link then takes it and holds it.
  first.reset();
  ASSERT_TRUE(wait_until([&] { return health().status == 200; }, std::chrono::seconds(10)));
  const auto link = upgrade(agent_token, "/api/v1/agents/connect");
  ASSERT_TRUE(link);
  RawAgentSocket& agent = *link;
  agent.send_text(nlohmann::json{
      {"type", "hello"},
      {"bench", "gate"},
      {"protocol_version", 1},
      {"driver", "sim"},
      {"capabilities", nlohmann::json::array()},
      {"operating_point", {{"rpm", 1500}, {"oil_psi", 60}, {"oil_temp_c", 90}}},
      {"period_s", 0.005},
      {"last_acked_seq",
       0}}.dump());
  ASSERT_EQ(agent.receive_type("welcome").value("type", ""), "welcome");
  EXPECT_EQ(health().status, 503);
  second.reset();
  EXPECT_TRUE(wait_until([&] { return health().status == 200; }, std::chrono::seconds(10)));
}

TEST_F(Listener, HealthStaysFastBesideIdleAndSlowlorisConnections) {
  ServerProcess server(db());
  std::vector<int> idle;
  for (int i = 0; i < 200; ++i) idle.push_back(connect_to(server.port()));
  for (int fd : idle) ASSERT_GE(fd, 0);
  // A slowloris client: one header byte every 50 ms.
  std::atomic<bool> stop{false};
  std::thread slowloris([&] {
    const int fd = connect_to(server.port());
    const std::string header = "GET /api/v1/health HTTP/1.1\r\nHost: x\r\nX-Slow: ";
    for (size_t i = 0; !stop; ++i) {
      if (!send_all(fd, std::string(1, i < header.size() ? header[i] : 'a'))) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    close(fd);
  });
  auto client = server.client();
  std::vector<double> ms;
  for (int i = 0; i < 60; ++i) {
    const auto started = Clock::now();
    EXPECT_EQ(client.get("/api/v1/health").status, 200);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - started).count());
  }
  stop = true;
  slowloris.join();
  for (int fd : idle) close(fd);
  std::sort(ms.begin(), ms.end());
  const double p99 = ms[static_cast<size_t>(0.99 * static_cast<double>(ms.size() - 1))];
  std::printf("[health] p50 %.2f ms, p99 %.2f ms beside 200 idle + 1 slowloris connections\n",
              ms[ms.size() / 2], p99);
  EXPECT_LT(p99, 50.0);
}

// Fails where reads share the import's connection (or its lock): the import below holds its write
// transaction open for 3 s, and /health or a GET that waited for it would take that long.
TEST_F(Listener, HealthAndReadsStayFastWhileA16MiBImportHoldsTheWriter) {
  ServerProcess server(db(), {{"VVT_TEST_HOLD_MS", "3000"}});
  const std::string csv = synthetic_experiment_csv(16, 6);
  ASSERT_GE(csv.size(), std::size_t{16} << 20);
  std::atomic<bool> done{false};
  int import_status = 0;
  double import_s = 0;
  std::thread import([&] {
    auto c = server.client();
    const auto started = Clock::now();
    import_status = c.post_csv("/api/v1/experiments", csv).status;
    import_s = std::chrono::duration<double>(Clock::now() - started).count();
    done = true;
  });
  auto client = server.client();
  std::vector<double> ms;
  for (int i = 0; !done; ++i) {
    const auto started = Clock::now();
    const auto r = client.get(i % 2 == 0 ? "/api/v1/health" : "/api/v1/experiments");
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - started).count());
    EXPECT_EQ(r.status, 200) << r.body;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  import.join();
  ASSERT_EQ(import_status, 201);
  // The import took the hold plus its parse and writes, so the loop sampled all of it.
  EXPECT_GE(import_s, 3.0);
  ASSERT_GE(ms.size(), 20u);
  std::sort(ms.begin(), ms.end());
  const double p99 = ms[static_cast<size_t>(0.99 * static_cast<double>(ms.size() - 1))];
  std::printf(
      "[import] %.1f MiB CSV imported in %.2f s; /health and GET /experiments meanwhile: %zu "
      "requests, p50 %.2f ms, p99 %.2f ms, max %.2f ms\n",
      static_cast<double>(csv.size()) / (1 << 20), import_s, ms.size(), ms[ms.size() / 2], p99,
      ms.back());
  EXPECT_LT(p99, 50.0);
  // The client asks one request at a time, so a wait for the writer is one sample of many: the
  // p99 would hide it (measured with reads on the writer: p99 18 ms, max 3,696 ms).
  EXPECT_LT(ms.back(), 1000.0);
  const auto list = client.get("/api/v1/experiments");
  EXPECT_EQ(nlohmann::json::parse(list.body)["total"], 1);
}

}  // namespace
}  // namespace vvt::integration
