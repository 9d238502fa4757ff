#pragma once
// The PostgreSQL StorageBackend, and the choice of backend from --db: a postgresql:// or
// postgres:// URL selects PostgreSQL, anything else is the path of a SQLite file.

#include <memory>
#include <string>

#include "storage_backend.hpp"

namespace vvt::server::pg {

// Connects, applies the PostgreSQL migrations (MigrationError on a newer schema) and builds the
// repositories on a pool. PgError when the server cannot be reached.
std::unique_ptr<StorageBackend> open_pg_storage(const ServerConfig& config);

// PostgreSQL for a URL, SQLite otherwise: the StorageOpener vvt-server uses.
std::unique_ptr<StorageBackend> open_storage(const ServerConfig& config);

// The URL with its password replaced by "***", for logs.
std::string redact_url(const std::string& url);

}  // namespace vvt::server::pg
