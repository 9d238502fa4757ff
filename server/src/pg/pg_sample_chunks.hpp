#pragma once
// The sample chunks (sample_chunks.hpp: the same encoding) in PostgreSQL, as bytea, shared by
// the experiment and agent repositories. Call inside a pool transaction.

#include <cstdint>
#include <vector>

#include "pg/pg_connection.hpp"
#include "vvt/ident/multirate_record.hpp"

namespace vvt::server::pg {

// Inserts every chunk of the record.
void pg_insert_samples(PgConnection& c, std::int64_t experiment_id,
                       const ident::MultirateRecord& record);
// Loads the samples of an experiment into record (r, u, y_time, y); input_period_s is left alone.
void pg_load_samples(PgConnection& c, std::int64_t experiment_id, ident::MultirateRecord& record);
// Appends one chunk of (a, b) pairs starting at sample `first` after the stream's last chunk.
void pg_append_chunk(PgConnection& c, std::int64_t experiment_id, const char* stream,
                     std::int64_t first, const std::vector<double>& a,
                     const std::vector<double>& b);

}  // namespace vvt::server::pg
