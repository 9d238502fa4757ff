// The driver of the fuzz targets where libFuzzer is not available (GCC, our CI compiler): runs
// LLVMFuzzerTestOneInput on every file of the seed corpus, then on a fixed number of mutations
// of them drawn from a seeded generator (bit flips, byte changes, truncations, insertions of
// format tokens, duplicated and erased chunks, splices of two inputs), so that a run is the
// same every time and a failure can be replayed. Built with ASan and UBSan, a crash, leak,
// undefined behaviour or uncaught exception ends the process; the input that caused it is
// written to ./fuzz-crash-input first (and can be replayed by passing that file).
//
//   fuzz_<target> [--mutations N] [--seed S] CORPUS_DIR_OR_FILE...

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

// The sanitizer runtime (and its death callback) is there only in a sanitized build; GCC ships
// the header either way, so the header alone does not say (a release build failed to link).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VVT_SANITIZED_BUILD 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define VVT_SANITIZED_BUILD 1
#endif
#if defined(VVT_SANITIZED_BUILD) && defined(__has_include)
#if __has_include(<sanitizer/common_interface_defs.h>)
#include <sanitizer/common_interface_defs.h>
#define VVT_HAVE_SANITIZER_API 1
#endif
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

using Input = std::vector<std::uint8_t>;

// The input running now, for the crash handlers (which may only make async-signal-safe calls).
const Input* g_current = nullptr;

void save_current() {
  if (!g_current) return;
  const int fd = ::open("fuzz-crash-input", O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  std::size_t done = 0;
  while (done < g_current->size()) {
    const auto n = ::write(fd, g_current->data() + done, g_current->size() - done);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  static const char kSaid[] = "fuzz: the failing input is in ./fuzz-crash-input\n";
  (void)!::write(STDERR_FILENO, kSaid, sizeof kSaid - 1);
}

extern "C" void on_abort(int signal) {
  save_current();
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

// Tokens of the formats under test (JSON, the experiment CSV, the UDP frames' magic numbers).
const std::vector<std::string>& tokens() {
  static const std::vector<std::string> t = {"{",
                                             "}",
                                             "[",
                                             "]",
                                             "\"",
                                             ":",
                                             ",",
                                             "null",
                                             "true",
                                             "false",
                                             "-",
                                             "0",
                                             "-1",
                                             "1e999",
                                             "1e-320",
                                             "0.005",
                                             "\\u0000",
                                             "\"type\"",
                                             "\"seq\"",
                                             "\n",
                                             "#",
                                             "# key: ",
                                             "t,r,u,y",
                                             "y_t",
                                             "VVTC",
                                             "VVTM",
                                             "VVTR",
                                             "\xff\xff\xff\xff",
                                             "\x00\x00\x00\x00"};
  return t;
}

Input mutate(const std::vector<Input>& corpus, std::mt19937_64& random) {
  auto pick = [&](std::size_t n) {
    return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(random);
  };
  Input x = corpus[pick(corpus.size())];
  const int steps = 1 + static_cast<int>(pick(4));
  for (int s = 0; s < steps; ++s) {
    switch (pick(7)) {
      case 0:  // flip a bit
        if (!x.empty()) x[pick(x.size())] ^= static_cast<std::uint8_t>(1u << pick(8));
        break;
      case 1:  // set a byte, often to an edge value
        if (!x.empty()) {
          static const std::uint8_t edges[] = {0, 1, 0x7f, 0x80, 0xff, '9', '"', '\\'};
          x[pick(x.size())] =
              pick(2) == 0 ? edges[pick(sizeof edges)] : static_cast<std::uint8_t>(pick(256));
        }
        break;
      case 2:  // truncate
        x.resize(pick(x.size() + 1));
        break;
      case 3: {  // insert a token of the format
        const std::string& t = tokens()[pick(tokens().size())];
        x.insert(x.begin() + static_cast<std::ptrdiff_t>(pick(x.size() + 1)), t.begin(), t.end());
        break;
      }
      case 4:  // duplicate a chunk
        if (!x.empty()) {
          const std::size_t from = pick(x.size()),
                            n = 1 + pick(std::min<std::size_t>(64, x.size() - from));
          const Input chunk(x.begin() + static_cast<std::ptrdiff_t>(from),
                            x.begin() + static_cast<std::ptrdiff_t>(from + n));
          x.insert(x.begin() + static_cast<std::ptrdiff_t>(pick(x.size() + 1)), chunk.begin(),
                   chunk.end());
        }
        break;
      case 5:  // erase a chunk
        if (!x.empty()) {
          const std::size_t from = pick(x.size()),
                            n = 1 + pick(std::min<std::size_t>(16, x.size() - from));
          x.erase(x.begin() + static_cast<std::ptrdiff_t>(from),
                  x.begin() + static_cast<std::ptrdiff_t>(from + n));
        }
        break;
      case 6: {  // splice: a prefix of this one, a suffix of another
        const Input& other = corpus[pick(corpus.size())];
        const std::size_t keep = pick(x.size() + 1), from = pick(other.size() + 1);
        x.resize(keep);
        x.insert(x.end(), other.begin() + static_cast<std::ptrdiff_t>(from), other.end());
        break;
      }
    }
  }
  if (x.size() > (1u << 20)) x.resize(1u << 20);
  return x;
}

Input read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return Input(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

int main(int argc, char** argv) {
  long mutations = 20000;
  std::uint64_t seed = 1;
  std::vector<Input> corpus;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--mutations" && i + 1 < argc) {
      mutations = std::strtol(argv[++i], nullptr, 10);
      continue;
    }
    if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
      continue;
    }
    const std::filesystem::path p(a);
    if (std::filesystem::is_directory(p)) {
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::recursive_directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());  // the same order every run
      for (const auto& f : files) corpus.push_back(read_file(f));
    } else if (std::filesystem::is_regular_file(p)) {
      corpus.push_back(read_file(p));
    } else {
      std::fprintf(stderr, "fuzz: no such corpus '%s'\n", a.c_str());
      return 2;
    }
  }
  if (corpus.empty()) {
    std::fprintf(stderr, "usage: %s [--mutations N] [--seed S] CORPUS_DIR_OR_FILE...\n", argv[0]);
    return 2;
  }
  std::signal(SIGABRT, on_abort);
#ifdef VVT_HAVE_SANITIZER_API
  __sanitizer_set_death_callback(save_current);
#endif
  for (const auto& input : corpus) {
    g_current = &input;
    LLVMFuzzerTestOneInput(input.data(), input.size());
  }
  std::mt19937_64 random(seed);
  for (long k = 0; k < mutations; ++k) {
    const Input x = mutate(corpus, random);
    g_current = &x;
    LLVMFuzzerTestOneInput(x.data(), x.size());
  }
  g_current = nullptr;
  std::printf("fuzz: %zu corpus inputs and %ld mutations (seed %llu) passed\n", corpus.size(),
              mutations, static_cast<unsigned long long>(seed));
  return 0;
}
