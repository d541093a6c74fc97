#include "ovm/io/figure.hpp"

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

namespace {

// Starts exe with args in dir, without a shell, its standard streams on /dev/null: 0 with
// its process id in pid, else posix_spawn's error number.
int spawn_in(const std::filesystem::path& dir, const std::filesystem::path& exe,
             const std::vector<std::string>& args, pid_t& pid) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  std::vector<std::string> words = {exe.string()};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const int spawned = posix_spawn(&pid, words[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return spawned;
}

}  // namespace

FigureOutcome run_figure_program(const std::filesystem::path& dir, const std::string& program,
                                 const std::vector<std::string>& args, const std::string& product) {
  const std::filesystem::path exe = find_on_path(program);
  std::string command = program;
  for (const std::string& a : args) command += " " + a;
  const std::string rerun = " Run `" + command + "` in this folder to draw " + product + ".";
  if (exe.empty()) return {false, program + " was not found on PATH." + rerun};

  std::error_code ec;
  std::filesystem::remove(dir / product, ec);
  pid_t pid = 0;
  const int spawned = spawn_in(dir, exe, args, pid);
  if (spawned != 0) {
    return {false, program + " could not be started (" + std::string(std::strerror(spawned)) +
                       ")." + rerun};
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return {false, "waiting for " + program + " failed." + rerun};
  }
  if (WIFSIGNALED(status)) {
    std::filesystem::remove(dir / product, ec);
    if (WTERMSIG(status) == SIGINT) {
      throw Interrupted("interrupted while " + program + " was drawing");
    }
    return {false,
            program + " was killed by signal " + std::to_string(WTERMSIG(status)) + "." + rerun};
  }
  if (WEXITSTATUS(status) != 0) {
    std::filesystem::remove(dir / product, ec);
    return {false,
            program + " failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")." + rerun};
  }
  if (!std::filesystem::exists(dir / product, ec)) {
    return {false, program + " exited normally but wrote no " + product + "." + rerun};
  }
  return {true, ""};
}

FigureOutcome run_gnuplot(const std::filesystem::path& dir, const std::string& script,
                          const std::string& png) {
  return run_figure_program(dir, "gnuplot", {script}, png);
}

}  // namespace ovm
