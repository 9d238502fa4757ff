// Fuzz target: the agent protocol decoders (api/agent_protocol.hpp), both directions. For any
// input a decoder either returns a message or throws ProtocolError (anything else escaping would
// take down the server's or the agent's I/O thread), and a decoded message survives
// encode -> decode unchanged (compared through its encoding: the structs have no ==).
#include <string>

#include "fuzz_check.hpp"
#include "vvt/api/agent_protocol.hpp"

namespace aa = vvt::api::agent;

namespace {

template <class Message, class Decode>
void round_trip(std::string_view text, Decode decode) {
  Message m;
  try {
    m = decode(text);
  } catch (const aa::ProtocolError&) {
    return;  // refused, naming why: fine
  }
  const std::string once = aa::encode(m);
  Message again;
  try {
    again = decode(once);
  } catch (const aa::ProtocolError& e) {
    vvt::fuzz::fail(("an encoded message is refused: " + std::string(e.what())).c_str(), __FILE__,
                    __LINE__);
  }
  VVT_FUZZ_CHECK(again.index() == m.index());
  VVT_FUZZ_CHECK(aa::encode(again) == once);
  VVT_FUZZ_CHECK(aa::type_name(again) == aa::type_name(m));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = vvt::fuzz::as_text(data, size);
  round_trip<aa::AgentMessage>(text,
                               [](std::string_view t) { return aa::decode_agent_message(t); });
  round_trip<aa::ServerMessage>(text,
                                [](std::string_view t) { return aa::decode_server_message(t); });
  return 0;
}
