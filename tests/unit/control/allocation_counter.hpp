// Counts every global operator new in the test binary, so a test can show that a code path
// allocates nothing. The replacement operators live in allocation_counter.cpp, a separate
// translation unit: if they were inlined into gtest's `new TestClass`, GCC would flag the
// malloc/free pair as a mismatched new/delete (-Wmismatched-new-delete, an error under -Werror).
#pragma once

namespace vvt::test {
long allocation_count();
}  // namespace vvt::test
