#pragma once
// The help text of every vvtctl verb, in one table (usage.cpp): `vvtctl VERB --help` prints it,
// and usage errors quote its first line.

#include <string>
#include <string_view>

namespace vvtctl {

// The whole help text of `verb` (synopsis, options, defaults); empty for an unknown verb.
std::string_view verb_help(std::string_view verb);

// Its synopsis (the first line and its indented continuations) on one line, for usage errors.
std::string synopsis(std::string_view verb);

// Online verbs also take --server and --token; their help ends with online_options_help().
bool is_online_verb(std::string_view verb);
std::string_view online_options_help();

}  // namespace vvtctl
