#include "ovm/io/progress.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <mutex>

namespace ovm {

namespace {
std::atomic<bool> g_quiet{false};
std::mutex g_mutex;
bool g_open = false;  // a redrawn line is on the terminal

bool terminal() {
  static const bool tty = ::isatty(STDERR_FILENO) == 1;
  return tty;
}
}  // namespace

void set_quiet(bool q) {
  g_quiet = q;
}
bool quiet() {
  return g_quiet;
}

void progress_note(const std::string& line) {
  if (g_quiet) return;
  std::lock_guard<std::mutex> g(g_mutex);
  if (g_open) std::fputc('\n', stderr);
  g_open = false;
  std::fprintf(stderr, "%s\n", line.c_str());
}

void progress_redraw(const std::string& line) {
  if (g_quiet) return;
  std::lock_guard<std::mutex> g(g_mutex);
  if (terminal()) {
    std::fprintf(stderr, "\r%s   ", line.c_str());
    g_open = true;
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void progress_done() {
  std::lock_guard<std::mutex> g(g_mutex);
  if (g_open) std::fputc('\n', stderr);
  g_open = false;
}

}  // namespace ovm
