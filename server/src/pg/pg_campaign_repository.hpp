#pragma once
// The PostgreSQL CampaignRepository: the same behaviour as the SQLite one
// (campaign_repository.hpp).

#include <memory>

#include "campaign_repository.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

std::unique_ptr<CampaignRepository> make_pg_campaign_repository(PgPool& pool);

}  // namespace vvt::server::pg
