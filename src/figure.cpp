#include "ovm/figure.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <vector>

extern char** environ;

namespace ovm {

std::filesystem::path find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::string all(path);
  std::size_t start = 0;
  while (start <= all.size()) {
    const std::size_t end = std::min(all.find(':', start), all.size());
    const std::filesystem::path dir = all.substr(start, end - start);
    if (!dir.empty()) {
      const std::filesystem::path candidate = dir / program;
      std::error_code ec;
      if (std::filesystem::is_regular_file(candidate, ec) &&
          ::access(candidate.c_str(), X_OK) == 0) {
        return candidate;
      }
    }
    start = end + 1;
  }
  return {};
}

FigureOutcome run_gnuplot(const std::filesystem::path& dir, const std::string& script,
                          const std::string& png) {
  const std::filesystem::path gnuplot = find_on_path("gnuplot");
  const std::string rerun = " Run `gnuplot " + script + "` in this folder to draw " + png + ".";
  if (gnuplot.empty()) return {false, "gnuplot was not found on PATH." + rerun};

  std::error_code ec;
  std::filesystem::remove(dir / png, ec);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  std::string arg0 = gnuplot.string();
  std::string arg1 = script;
  std::vector<char*> argv = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, arg0.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    return {false,
            "gnuplot could not be started (" + std::string(std::strerror(spawned)) + ")." + rerun};
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return {false, "waiting for gnuplot failed." + rerun};
  }
  if (WIFSIGNALED(status)) {
    std::filesystem::remove(dir / png, ec);
    if (WTERMSIG(status) == SIGINT) throw Interrupted("interrupted while gnuplot was drawing");
    return {false,
            "gnuplot was killed by signal " + std::to_string(WTERMSIG(status)) + "." + rerun};
  }
  if (WEXITSTATUS(status) != 0) {
    std::filesystem::remove(dir / png, ec);
    return {false,
            "gnuplot failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")." + rerun};
  }
  if (!std::filesystem::exists(dir / png, ec)) {
    return {false, "gnuplot exited normally but wrote no " + png + "." + rerun};
  }
  return {true, ""};
}

}  // namespace ovm
