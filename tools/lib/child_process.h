// A child process for tests and benchmarks: started with fork/execv in a process group of
// its own, stdout and stderr to files; stopped with SIGTERM (so RouDi and twinspind clean
// up) and killed only when it does not exit in time.
#pragma once

#include <chrono>
#include <csignal>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace twinspin::tools {

/// A child process with stdout and stderr sent to files.
class Child {
 public:
  Child() = default;
  Child(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path)
      : pid_(spawn(argv, out_path, err_path)) {}
  ~Child() { stop(5.0); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  Child(Child&& o) noexcept : pid_(o.pid_), status_(o.status_) { o.pid_ = -1; }
  Child& operator=(Child&& o) noexcept {
    std::swap(pid_, o.pid_);
    std::swap(status_, o.status_);
    return *this;
  }

  [[nodiscard]] bool running() {
    if (pid_ <= 0) return false;
    int st = 0;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      status_ = st;
      pid_ = -1;
      return false;
    }
    return true;
  }

  /// Waits up to timeout_s for the exit; the exit code, or -1 (still running / killed by a signal).
  int wait(double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (running()) return -1;
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }

  /// SIGTERM, wait up to timeout_s, then SIGKILL. The exit code (-1 when it had to be killed).
  int stop(double timeout_s) {
    if (pid_ <= 0) return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
    ::kill(pid_, SIGTERM);
    const int code = wait(timeout_s);
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
      pid_ = -1;
      return -1;
    }
    return code;
  }

  [[nodiscard]] pid_t pid() const { return pid_; }

 private:
  static pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path) {
    // Everything that allocates happens before fork(): the parent may have other threads.
    std::vector<char*> args;
    args.reserve(argv.size() + 1);
    // execv takes char* const[]; it does not write them.
    for (const auto& a : argv)
      args.push_back(const_cast<char*>(a.c_str()));  // NOLINT(cppcoreguidelines-pro-type-const-cast)
    args.push_back(nullptr);
    // The output files are made (emptied) before fork(): once spawn() returns, a reader sees
    // the new child's output only, never what an earlier child left under the same name.
    // O_CLOEXEC: no child another thread starts meanwhile inherits them.
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setpgid(0, 0);
      // A parent that dies without stopping it (a sanitizer's halt, a crash, ctest's timeout
      // kill) takes the child along: an orphaned twinspind would keep RouDi's clients and
      // the machine-wide test lock it inherited.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      // dup2 leaves the copies on 1 and 2 open across exec (no O_CLOEXEC on them).
      if (out >= 0) ::dup2(out, 1);
      if (err >= 0) ::dup2(err, 2);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    if (out >= 0) ::close(out);
    if (err >= 0) ::close(err);
    return pid;
  }

  pid_t pid_ = -1;
  int status_ = 0;
};

}  // namespace twinspin::tools
