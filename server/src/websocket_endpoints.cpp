#include "websocket_endpoints.hpp"

#include <memory>

#include "agent_session.hpp"
#include "application.hpp"
#include "stream_session.hpp"

namespace vvt::server {

void start_websocket_session(const std::string& endpoint, boost::beast::tcp_stream stream,
                             boost::beast::http::request<boost::beast::http::string_body> request,
                             Application& app, std::unique_ptr<ConnectionGate::Ticket> ticket) {
  if (endpoint == kAgentEndpoint) {
    std::make_shared<AgentSession>(std::move(stream), app.agent_services(), std::move(ticket))
        ->start(std::move(request));
  } else if (endpoint == kStreamEndpoint) {
    std::make_shared<StreamSession>(std::move(stream), app.streams(), app.hub(), std::move(ticket))
        ->start(std::move(request));
  }
  // An unknown name cannot be registered (see Router::add_websocket callers); the socket closes.
}

}  // namespace vvt::server
