// Fuzz target: the server's reading of JSON request bodies (server/src/json_input.hpp) and the
// readers the routes apply to them: plans, operating points, models and controllers. Any input
// either reads or is refused with one of the errors the server answers with a 4xx (Problem,
// JsonError, InvalidArgument, DataError, NumericalError); anything else would be a 500 for bad
// input, or worse. What reads survives to_json -> from_json -> to_json unchanged.
#include <string>

#include "fuzz_check.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "vvt/api/agent_protocol.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"

namespace {

using nlohmann::json;

// Runs `read`; bad input must come out as one of the errors the server maps to a 4xx.
template <class Read>
void refused_as_4xx(Read read) {
  try {
    read();
  } catch (const vvt::server::Problem& p) {
    VVT_FUZZ_CHECK(p.status() >= 400 && p.status() < 500);
  } catch (const vvt::api::JsonError&) {
  } catch (const vvt::InvalidArgument&) {
  } catch (const vvt::DataError&) {
  } catch (const vvt::NumericalError&) {
  }
}

const json& member_or_self(const json& j, const char* key) {
  return j.contains(key) ? j[key] : j;
}

void read_body(const json& body) {
  refused_as_4xx([&] {
    const auto plan = vvt::api::agent::plan_from_json(member_or_self(body, "plan"));
    const json once = vvt::api::agent::plan_to_json(plan);
    VVT_FUZZ_CHECK(vvt::api::agent::plan_to_json(vvt::api::agent::plan_from_json(once)) == once);
  });
  refused_as_4xx([&] {
    const auto op =
        vvt::api::agent::operating_point_from_json(member_or_self(body, "operating_point"));
    const json once = vvt::api::agent::operating_point_to_json(op);
    VVT_FUZZ_CHECK(vvt::api::agent::operating_point_to_json(
                       vvt::api::agent::operating_point_from_json(once)) == once);
  });
  refused_as_4xx([&] {
    const auto model = vvt::api::model_from_json(member_or_self(body, "model"));
    const json once = vvt::api::model_to_json(model);
    VVT_FUZZ_CHECK(vvt::api::model_to_json(vvt::api::model_from_json(once)) == once);
  });
  refused_as_4xx([&] {
    const auto controller = vvt::api::controller_from_json(member_or_self(body, "controller"));
    const json once = vvt::api::controller_to_json(controller);
    VVT_FUZZ_CHECK(vvt::api::controller_to_json(vvt::api::controller_from_json(once)) == once);
  });
  // The typed member readers, as a route uses them (every getter, then done()).
  refused_as_4xx([&] {
    vvt::server::ObjectReader in(body, "body");
    (void)in.optional_string("name");
    (void)in.optional_number("rpm");
    (void)in.optional_integer("seed");
    (void)in.optional_bool("wait");
    (void)in.optional_id("bench_id");
    if (in.has("r")) (void)in.required_number_array("r");
    if (in.has("params")) (void)in.required_object("params");
    (void)in.optional_value("plan");
    in.done();
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto request =
      vvt::server::make_request("POST", "/api/v1/fuzz", std::string(vvt::fuzz::as_text(data, size)),
                                {{"Content-Type", "application/json"}});
  refused_as_4xx([&] { read_body(vvt::server::parse_json_object_body(request)); });
  return 0;
}
