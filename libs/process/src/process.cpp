#include "pkm/process/process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace pkm::process {

namespace {

using Clock = std::chrono::steady_clock;

void closeFd(int& fd) {
  if (fd >= 0) close(fd);
  fd = -1;
}

std::runtime_error sysError(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}

// The parent's environment with `extra` ("NAME=value") added or replacing entries.
std::vector<std::string> environment(const std::vector<std::string>& extra) {
  std::vector<std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) env.emplace_back(*e);
  for (const auto& x : extra) {
    const std::string key = x.substr(0, x.find('=') + 1);
    const auto it = std::find_if(env.begin(), env.end(),
                                 [&](const std::string& e) { return e.rfind(key, 0) == 0; });
    if (it != env.end()) {
      *it = x;
    } else {
      env.push_back(x);
    }
  }
  return env;
}

std::vector<char*> pointers(std::vector<std::string>& words) {
  std::vector<char*> p;
  for (auto& w : words) p.push_back(w.data());
  p.push_back(nullptr);
  return p;
}

}  // namespace

std::string describeStatus(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const char* name = sigabbrev_np(WTERMSIG(status));
    return std::string("killed by ") + (name != nullptr
                                            ? std::string("SIG") + name
                                            : "signal " + std::to_string(WTERMSIG(status)));
  }
  return "status " + std::to_string(status);
}

int exitCode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

std::string findExecutable(const std::string& name) {
  if (name.find('/') != std::string::npos) return access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  const std::string dirs = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const auto colon = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, colon - start);
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    start = colon + 1;
  }
  return "";
}

Process::Process(Options o) : own_group_(o.own_process_group) {
  if (o.argv.empty()) throw std::runtime_error("process: no executable given");
  argv0_ = o.argv[0];
  int out[2] = {-1, -1}, err[2] = {-1, -1};
  int log_fd = -1;
  const auto closeAll = [&] {
    for (int* fd : {&out[0], &out[1], &err[0], &err[1], &log_fd}) closeFd(*fd);
  };
  if (o.output == Options::Output::kCapture) {
    if (pipe2(out, O_CLOEXEC) != 0) throw sysError("pipe");
    if (pipe2(err, O_CLOEXEC) != 0) {
      closeAll();
      throw sysError("pipe");
    }
  } else if (o.output == Options::Output::kFile) {
    log_fd = open(o.log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) throw sysError(o.log_file);
  }
  // Everything the child needs, prepared before fork (only async-signal-safe calls after).
  std::vector<std::string> env = environment(o.env);
  std::vector<char*> argv = pointers(o.argv);
  std::vector<char*> envp = pointers(env);
  const std::string exec_error = "cannot execute " + argv0_ + "\n";
  const pid_t parent = getpid();
  const int death_signal = o.parent_death_signal;
  const bool own_group = o.own_process_group;
  const bool stdin_null = o.stdin_null;

  pid_ = fork();
  if (pid_ < 0) {
    closeAll();
    throw sysError("fork");
  }
  if (pid_ == 0) {
    if (own_group) setpgid(0, 0);
    if (death_signal != 0) {
      prctl(PR_SET_PDEATHSIG, death_signal);
      if (getppid() != parent) _exit(1);  // the parent died before prctl
    }
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);  // the mask survives exec
    ::signal(SIGPIPE, SIG_DFL);                // so does an ignored disposition
    const int to = out[1] >= 0 ? out[1] : log_fd;
    const int to_err = err[1] >= 0 ? err[1] : log_fd;
    if (to >= 0) dup2(to, STDOUT_FILENO);
    if (to_err >= 0) dup2(to_err, STDERR_FILENO);
    if (stdin_null) {
      const int devnull = open("/dev/null", O_RDONLY | O_CLOEXEC);
      if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    }
    execve(argv[0], argv.data(), envp.data());
    const ssize_t ignored = write(STDERR_FILENO, exec_error.data(), exec_error.size());
    (void)ignored;
    _exit(127);
  }
  if (own_group) setpgid(pid_, pid_);  // also from the parent, so that signal() works at once
  closeFd(out[1]);
  closeFd(err[1]);
  closeFd(log_fd);
  out_fd_ = out[0];
  err_fd_ = err[0];
  for (int fd : {out_fd_, err_fd_}) {
    if (fd >= 0) fcntl(fd, F_SETFL, O_NONBLOCK);
  }
  // Our unreaped child: its pid cannot have been reused. Without pidfds (kernel < 5.3) the
  // waits poll waitpid every 10 ms instead.
  pid_fd_ = static_cast<int>(syscall(SYS_pidfd_open, pid_, 0));
  if (pid_fd_ >= 0) fcntl(pid_fd_, F_SETFD, FD_CLOEXEC);
}

Process::~Process() {
  if (!status_ && pid_ > 0) {
    kill(own_group_ ? -pid_ : pid_, SIGKILL);
    reap(true);
  }
  closeFd(out_fd_);
  closeFd(err_fd_);
  closeFd(pid_fd_);
}

bool Process::reap(bool block) {
  if (status_) return true;
  int st = 0;
  pid_t r;
  do {
    r = waitpid(pid_, &st, block ? 0 : WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r != pid_) return false;
  status_ = st;
  closeFd(pid_fd_);
  return true;
}

bool Process::running() {
  return !reap(false);
}

bool Process::signal(int sig) {
  if (status_ || pid_ <= 0) return false;
  return kill(own_group_ ? -pid_ : pid_, sig) == 0;
}

void Process::readAvailable(Stream s) {
  int& fd = s == Stream::kOut ? out_fd_ : err_fd_;
  std::string& buf = s == Stream::kOut ? out_ : err_;
  char chunk[4096];
  while (fd >= 0) {
    const ssize_t n = read(fd, chunk, sizeof chunk);
    if (n > 0) {
      buf.append(chunk, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    if (n < 0 && errno == EINTR) continue;
    closeFd(fd);  // EOF or error
  }
}

std::vector<std::string> Process::takeLines(Stream s, bool flush_partial) {
  std::string& buf = s == Stream::kOut ? out_ : err_;
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (true) {
    const auto nl = buf.find('\n', start);
    if (nl == std::string::npos) break;
    lines.push_back(buf.substr(start, nl - start + 1));
    start = nl + 1;
  }
  buf.erase(0, start);
  if (!buf.empty() && (flush_partial || buf.size() > 65536)) {
    lines.push_back(buf + "\n");
    buf.clear();
  }
  return lines;
}

bool Process::pumpOnce(Clock::time_point until) {
  pollfd fds[3];
  nfds_t n = 0;
  for (int fd : {out_fd_, err_fd_, status_ ? -1 : pid_fd_}) {
    if (fd >= 0) fds[n++] = {fd, POLLIN, 0};
  }
  const bool without_pidfd = !status_ && pid_fd_ < 0;
  if (n == 0 && !without_pidfd) return false;  // nothing left to wait for
  const auto left = std::chrono::ceil<std::chrono::milliseconds>(until - Clock::now());
  if (left.count() <= 0) return false;
  const int ms =
      static_cast<int>(without_pidfd ? std::min<long long>(left.count(), 10) : left.count());
  const int r = poll(fds, n, ms);
  if (r < 0) return errno == EINTR;
  for (nfds_t i = 0; i < n; ++i) {
    if (fds[i].revents == 0) continue;
    if (fds[i].fd == out_fd_) {
      readAvailable(Stream::kOut);
    } else if (fds[i].fd == err_fd_) {
      readAvailable(Stream::kErr);
    } else {
      reap(false);
    }
  }
  if (without_pidfd) reap(false);
  return r > 0 || Clock::now() < until;
}

std::optional<int> Process::wait(std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (!status_ || out_fd_ >= 0 || err_fd_ >= 0) {
    if (!pumpOnce(until)) {
      reap(false);
      if (status_ && out_fd_ < 0 && err_fd_ < 0) break;
      return std::nullopt;  // the timeout (or a grandchild still holds a pipe)
    }
  }
  return status_;
}

int Process::stop(int sig, std::chrono::milliseconds grace) {
  if (!status_) {
    signal(sig);
    const auto until = Clock::now() + grace;
    while (!reap(false) && pumpOnce(until)) {
    }
    if (!status_) {
      kill(own_group_ ? -pid_ : pid_, SIGKILL);
      reap(true);
    }
  }
  readAvailable(Stream::kOut);
  readAvailable(Stream::kErr);
  return *status_;
}

bool Process::readUntil(const std::string& needle, std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  const auto seen = [&] {
    return out_.find(needle) != std::string::npos || err_.find(needle) != std::string::npos;
  };
  while (!seen()) {
    if (!pumpOnce(until)) return seen();
  }
  return true;
}

bool Process::readLines(std::size_t lines, std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (static_cast<std::size_t>(std::count(out_.begin(), out_.end(), '\n')) < lines) {
    if (!pumpOnce(until)) return false;
  }
  return true;
}

void Process::pumpFor(std::chrono::milliseconds slice) {
  const auto until = Clock::now() + slice;
  while (pumpOnce(until)) {
  }
}

int runForked(const std::function<int()>& body) {
  const pid_t pid = fork();
  if (pid < 0) throw sysError("fork");
  if (pid == 0) {
    int code = 125;
    try {
      code = body();
    } catch (...) {
    }
    _exit(code);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace pkm::process
