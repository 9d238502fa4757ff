#pragma once
// The PostgreSQL AgentRepository: the same behaviour as the SQLite one (agent_repository.hpp).

#include <memory>

#include "agent_repository.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

std::unique_ptr<AgentRepository> make_pg_agent_repository(PgPool& pool);

}  // namespace vvt::server::pg
