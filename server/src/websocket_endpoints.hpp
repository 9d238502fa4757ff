#pragma once
// The WebSocket endpoints the router names (Route::websocket): the HTTP session hands an upgrade
// request and its connection to the endpoint's session class here, with the connection's place in
// the ConnectionGate, which the session holds until the socket closes (so that the caps count
// WebSockets too).

#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <memory>
#include <string>

#include "connection_gate.hpp"

namespace vvt::server {

class Application;

inline constexpr const char* kAgentEndpoint = "agents";
inline constexpr const char* kStreamEndpoint = "stream";

void start_websocket_session(const std::string& endpoint, boost::beast::tcp_stream stream,
                             boost::beast::http::request<boost::beast::http::string_body> request,
                             Application& app, std::unique_ptr<ConnectionGate::Ticket> ticket);

}  // namespace vvt::server
