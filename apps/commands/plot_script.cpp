#include "plot_script.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common.hpp"

extern char** environ;

namespace hexapose::apps {

bool runPlotScript(const char* who, const std::string& script, const std::string& folder) {
  const std::filesystem::path dir = shippedDir(ShippedData::Plots);
  if (dir.empty()) {
    std::fprintf(stderr, "%s: no plot scripts beside the binary (share/hexapose/plots or the source tree)\n", who);
    return false;
  }
  const std::string python = "/usr/bin/python3", path = (dir / script).string();
  std::string arg0 = python, arg1 = path, arg2 = folder;
  char* argv[] = {arg0.data(), arg1.data(), arg2.data(), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv, environ);
  if (spawned != 0) {
    std::fprintf(stderr, "%s: cannot run %s: %s\n", who, python.c_str(), std::strerror(spawned));
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      std::fprintf(stderr, "%s: waiting for the plot script failed: %s\n", who, std::strerror(errno));
      return false;
    }
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "%s: the plot script failed: %s %s '%s'\n", who, python.c_str(), path.c_str(), folder.c_str());
    return false;
  }
  return true;
}

}  // namespace hexapose::apps
