#pragma once
// The executors of the identify, design and analyze jobs: load the inputs (briefly, through
// the repositories), compute with the core (no lock held), and return the commit that stores what
// was made. The mapping of results to JSON is the shared one of vvt_api, so a server job and the
// offline vvtctl verb give the same output for the same input.

#include "job_runner.hpp"
#include "repositories.hpp"

namespace vvt::server {

JobCommit run_identify_job(Repositories& repos, const JobInput& job);
JobCommit run_design_job(Repositories& repos, const JobInput& job);
JobCommit run_analyze_job(Repositories& repos, const JobInput& job);

}  // namespace vvt::server
