#pragma once
// Shared plumbing of the online verbs (benches, experiments, models, families, controllers, jobs,
// tokens, health): the server connection (--server URL or VVT_SERVER, --token T or VVT_TOKEN) and
// printing. Success prints the response JSON on stdout (exit 0); an HTTP error prints one line
// "HTTP <status>: <detail> (field <field>)" on stderr and exits 1.

#include <initializer_list>
#include <memory>
#include <set>
#include <string>
#include <utility>

#include "arguments.hpp"
#include "http_client.hpp"

namespace vvtctl {

// The options every online verb takes, merged with the verb's own.
std::set<std::string> online_options(std::initializer_list<std::string> extra);

std::unique_ptr<vvt::client::HttpClient> connect(const ParsedArguments& args);

// The server URL (--server, else VVT_SERVER, else http://127.0.0.1:8080) and its path prefix
// ("/vvt" of http://host:8080/vvt/, "" without one): a server behind a reverse proxy lives under
// it, and so do the targets the server hands out (the stream ticket's URL).
std::string server_url(const ParsedArguments& args);
std::string path_prefix(const std::string& url);

// Prints a successful response (JSON pretty-printed; other bodies verbatim); returns the exit code.
int print_response(const vvt::client::HttpResponse& response);

// "?a=1&b=2" from the options present (option name -> query parameter), "" if none.
std::string query_string(const ParsedArguments& args,
                         std::initializer_list<std::pair<const char*, const char*>> mapping);

// The action (first positional) and, if `needs_id`, a positive integer id (second positional).
std::string action_of(const ParsedArguments& args, const std::string& usage);
std::string id_of(const ParsedArguments& args, const std::string& usage);

std::string read_text_file(const std::string& path);

}  // namespace vvtctl
