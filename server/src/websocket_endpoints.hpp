#pragma once
// The WebSocket endpoints the router names (Route::websocket): the HTTP session hands an upgrade
// request and its connection to the endpoint's session class here.

#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <string>

namespace vvt::server {

class Application;

inline constexpr const char* kAgentEndpoint = "agents";
inline constexpr const char* kStreamEndpoint = "stream";

void start_websocket_session(const std::string& endpoint, boost::beast::tcp_stream stream,
                             boost::beast::http::request<boost::beast::http::string_body> request,
                             Application& app);

}  // namespace vvt::server
