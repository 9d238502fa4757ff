#pragma once
// One page of a repository's list, with the number of rows in the whole list.

#include <cstdint>
#include <vector>

namespace vvt::server {

template <class T>
struct Paged {
  std::vector<T> items;
  std::int64_t total = 0;
};

}  // namespace vvt::server
