// vvt-server: the design server (REST API over SQLite or PostgreSQL, job runner, static
// dashboard).

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "application.hpp"
#include "config.hpp"
#include "embedded_resources.hpp"
#include "http_listener.hpp"
#include "log.hpp"
#include "migrations.hpp"
#include "pg/pg_storage.hpp"

int main(int argc, char** argv) {
  using namespace vvt::server;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << config_usage();
    return 0;
  }
  ServerConfig config;
  try {
    config = parse_config(args, [](const char* name) -> const char* { return std::getenv(name); });
  } catch (const ConfigError& e) {
    std::cerr << "vvt-server: " << e.what() << "\n" << config_usage();
    return 2;
  }
  configure_log(config.log_level, config.log_format);
  try {
    Application app(config, pg::open_storage);
    HttpListener listener(app, config);
    app.start_workers();
    // Scripts and tests read this line to learn the port (with --port 0).
    std::cout << "vvt-server listening on " << config.bind << ":" << listener.port()
              << " (database " << app.storage().where() << ", schema version "
              << app.repos().status.schema_version() << ")" << std::endl;
    log_event(LogLevel::info, "started",
              {{"bind", config.bind},
               {"port", listener.port()},
               {"database", app.storage().where()},
               {"schema_version", app.repos().status.schema_version()},
               {"version", server_version()}});
    listener.run(config.io_threads, [&app, &config] {
      log_event(LogLevel::info, "shutting_down", {{"drain_timeout_s", config.drain_timeout_s}});
      app.stop_workers();
    });
    app.stop_workers();
    app.stop_agents();  // before the listener and its I/O context go
    log_event(LogLevel::info, "stopped", {});
    return 0;
  } catch (const MigrationError& e) {
    log_event(LogLevel::error, "migration_failed", {{"error", e.what()}});
    return 3;
  } catch (const std::exception& e) {
    log_event(LogLevel::error, "failed", {{"error", e.what()}});
    return 1;
  }
}
