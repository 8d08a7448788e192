#include "launch_children.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "pkm/dds/shm_cleanup.hpp"

namespace pkm::cli {

namespace {

sigset_t handledSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  sigaddset(&set, SIGCHLD);
  return set;
}

void closeFd(int& fd) {
  if (fd >= 0) close(fd);
  fd = -1;
}

using Clock = std::chrono::steady_clock;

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

ChildSet::ChildSet() {
  const sigset_t set = handledSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // delivered through signal_fd_ only
  signal(SIGPIPE, SIG_IGN);  // a closed stdout must not kill pkm (and orphan the children)
  signal_fd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
  wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (signal_fd_ < 0 || wake_fd_ < 0) {
    throw std::runtime_error(std::string("cannot create the signal / event fds: ") +
                             std::strerror(errno));
  }
}

ChildSet::~ChildSet() {
  killAllNow();
  for (auto& c : children_) {
    closeFd(c.out_fd);
    closeFd(c.err_fd);
  }
  closeFd(signal_fd_);
  closeFd(wake_fd_);
}

pid_t ChildSet::start(const ChildSpec& spec) {
  int out[2], err[2];
  if (pipe2(out, O_CLOEXEC) != 0)
    throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  if (pipe2(err, O_CLOEXEC) != 0) {
    close(out[0]);
    close(out[1]);
    throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  }
  // Everything the child needs, prepared before fork (only async-signal-safe calls after).
  std::vector<std::string> words = {spec.path};
  words.insert(words.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const std::string exec_error = "cannot execute " + spec.path + "\n";
  const pid_t parent = getpid();

  const pid_t pid = fork();
  if (pid < 0) {
    for (int fd : {out[0], out[1], err[0], err[1]}) close(fd);
    throw std::runtime_error("fork: " + std::string(std::strerror(errno)));
  }
  if (pid == 0) {
    setpgid(0, 0);                      // own group: the terminal's Ctrl-C goes to pkm only
    prctl(PR_SET_PDEATHSIG, SIGTERM);   // pkm killed -> the child is told to stop
    if (getppid() != parent) _exit(1);  // pkm died before prctl
    const sigset_t set = handledSignals();
    sigprocmask(SIG_UNBLOCK, &set, nullptr);  // the mask survives exec
    signal(SIGPIPE, SIG_DFL);                 // so does an ignored disposition
    dup2(out[1], STDOUT_FILENO);
    dup2(err[1], STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY | O_CLOEXEC);  // no terminal input
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    execv(argv[0], argv.data());
    const ssize_t ignored = write(STDERR_FILENO, exec_error.data(), exec_error.size());
    (void)ignored;
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent, so that signalAll works at once
  close(out[1]);
  close(err[1]);
  fcntl(out[0], F_SETFL, O_NONBLOCK);
  fcntl(err[0], F_SETFL, O_NONBLOCK);
  Child c;
  c.name = spec.name;
  c.pid = pid;
  c.out_fd = out[0];
  c.err_fd = err[0];
  c.running = true;
  children_.push_back(std::move(c));
  return pid;
}

void ChildSet::writeLocked(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // stdout closed: drop the output, keep supervising
    done += static_cast<std::size_t>(n);
  }
}

void ChildSet::log(const std::string& line, bool to_stderr) {
  std::lock_guard lock(out_mutex_);
  writeLocked(to_stderr ? STDERR_FILENO : STDOUT_FILENO, "[launch] " + line + "\n");
}

void ChildSet::emit(const std::string& prefix, std::string& buf, bool err, bool flush_partial) {
  std::string lines;
  std::size_t start = 0;
  while (true) {
    const auto nl = buf.find('\n', start);
    if (nl == std::string::npos) break;
    lines += prefix + buf.substr(start, nl - start + 1);
    start = nl + 1;
  }
  buf.erase(0, start);
  if (!buf.empty() && (flush_partial || buf.size() > 65536)) {
    lines += prefix + buf + "\n";
    buf.clear();
  }
  if (lines.empty()) return;
  std::lock_guard lock(out_mutex_);
  writeLocked(err ? STDERR_FILENO : STDOUT_FILENO, lines);
}

void ChildSet::readFd(Child& c, bool err) {
  int& fd = err ? c.err_fd : c.out_fd;
  std::string& buf = err ? c.err_buf : c.out_buf;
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
  emit("[" + c.name + "] ", buf, err, fd < 0);
}

void ChildSet::drain(Child& c) {
  readFd(c, false);
  readFd(c, true);
}

void ChildSet::reap() {
  for (auto& c : children_) {
    if (!c.running) continue;
    int status = 0;
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.running = false;
      c.status = status;
      drain(c);  // its last lines before the news of its exit
      pending_.push_back({ChildEvent::kExited, 0, c.name, status});
    }
  }
}

ChildEvent ChildSet::pump(std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (pending_.empty()) {
    std::vector<pollfd> fds = {{signal_fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    std::vector<std::pair<Child*, bool>> owners;
    for (auto& c : children_) {
      if (c.out_fd >= 0) {
        fds.push_back({c.out_fd, POLLIN, 0});
        owners.emplace_back(&c, false);
      }
      if (c.err_fd >= 0) {
        fds.push_back({c.err_fd, POLLIN, 0});
        owners.emplace_back(&c, true);
      }
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
    if (left.count() <= 0) return {};
    const int n = poll(fds.data(), fds.size(), static_cast<int>(left.count()));
    if (n < 0 && errno != EINTR)
      throw std::runtime_error("poll: " + std::string(std::strerror(errno)));
    if (n <= 0) continue;
    for (std::size_t i = 2; i < fds.size(); ++i) {
      if (fds[i].revents != 0) readFd(*owners[i - 2].first, owners[i - 2].second);
    }
    if (fds[0].revents & POLLIN) {
      signalfd_siginfo info{};
      while (read(signal_fd_, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
        if (info.ssi_signo == SIGCHLD) {
          reap();
        } else {
          pending_.push_back({ChildEvent::kSignal, static_cast<int>(info.ssi_signo), "", 0});
        }
      }
    }
    if (fds[1].revents & POLLIN) {
      std::uint64_t v = 0;
      if (read(wake_fd_, &v, sizeof v) == static_cast<ssize_t>(sizeof v)) {
        pending_.push_back({ChildEvent::kWake, 0, "", 0});
      }
    }
  }
  ChildEvent e = pending_.front();
  pending_.pop_front();
  return e;
}

void ChildSet::wake() {
  const std::uint64_t one = 1;
  const ssize_t ignored = write(wake_fd_, &one, sizeof one);
  (void)ignored;
}

void ChildSet::signalAll(int sig) {
  for (const auto& c : children_) {
    if (c.running) kill(-c.pid, sig);
  }
}

int ChildSet::running() const {
  int n = 0;
  for (const auto& c : children_) n += c.running ? 1 : 0;
  return n;
}

int ChildSet::shutdown(int sig, std::chrono::milliseconds grace,
                       const std::vector<std::string>& last) {
  shutdown_signal_ = sig;
  const auto until = Clock::now() + grace;
  // Stage 0: every child not in `last`; stage i > 0: the children named last[i - 1]. A stage
  // waits for the one before at most grace / (number of stages): a child that ignores the
  // signal must not keep the gateway from disabling the drives; it is killed at the end.
  const std::size_t stages = last.size() + 1;
  const auto stageOf = [&](const Child& c) {
    const auto it = std::find(last.begin(), last.end(), c.name);
    return it == last.end() ? std::size_t{0} : static_cast<std::size_t>(it - last.begin()) + 1;
  };
  const auto runningIn = [&](std::size_t stage) {
    int n = 0;
    for (const auto& c : children_) {
      n += c.running && (stage == stages || stageOf(c) == stage) ? 1 : 0;
    }
    return n;
  };
  bool cut = false;
  // Pumps until the children of `stage` (stages: every child) exited or `end` passed.
  const auto waitFor = [&](std::size_t stage, Clock::time_point end) {
    while (!cut && runningIn(stage) > 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
      if (left.count() <= 0) return;
      const ChildEvent e = pump(left);
      if (e.kind == ChildEvent::kSignal && (e.signal == SIGINT || e.signal == SIGTERM)) {
        log(std::string("second SIG") + sigabbrev_np(e.signal) + ": killing at once", true);
        cut = true;
      }
      if (e.kind == ChildEvent::kExited) {
        const bool clean = (WIFEXITED(e.status) && WEXITSTATUS(e.status) == 0) ||
                           (WIFSIGNALED(e.status) && WTERMSIG(e.status) == sig);
        log(e.name + " stopped (" + describeStatus(e.status) + ")", !clean);
      }
    }
  };
  for (std::size_t stage = 0; stage < stages && !cut; ++stage) {
    for (const auto& c : children_) {
      if (c.running && stageOf(c) == stage) kill(-c.pid, sig);
    }
    if (stage + 1 < stages) {
      waitFor(stage, std::min(until, Clock::now() + grace / static_cast<int>(stages)));
    }
  }
  waitFor(stages, until);  // everyone, up to the grace
  const int before = killed_;
  if (running() > 0) {
    for (const auto& c : children_) {
      if (c.running) log(c.name + " did not stop in time: SIGKILL", true);
    }
    killAllNow();
  }
  return killed_ - before;
}

void ChildSet::killAllNow() {
  bool any = false;
  std::vector<pid_t> killed;
  for (auto& c : children_) {
    if (!c.running) continue;
    kill(-c.pid, SIGKILL);
    int status = 0;
    while (waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
    }
    c.running = false;
    c.status = status;
    drain(c);
    ++killed_;
    killed.push_back(c.pid);
    any = true;
  }
  if (!any) return;
  // The killed processes could not remove their Fast DDS shared-memory segments and ports.
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) {
      dup2(devnull, STDOUT_FILENO);
      dup2(devnull, STDERR_FILENO);
    }
    const sigset_t set = handledSignals();
    sigprocmask(SIG_UNBLOCK, &set, nullptr);
    execlp("fastdds", "fastdds", "shm", "clean", static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  if (pid > 0) {
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  if (pid > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    log("cleaned the killed processes' shared memory (fastdds shm clean)");
  } else {
    log("could not run `fastdds shm clean` (" + (pid > 0 ? describeStatus(status) : "fork failed") +
            "): /dev/shm/fastrtps_* of the killed processes may remain",
        true);
  }
  if (const int n = dds::removeDataSharingSegments(killed); n > 0) {
    log("removed " + std::to_string(n) + " data-sharing segment(s) of the killed processes " +
        "(/dev/shm/fast_datasharing_*)");
  }
}

bool ChildSet::allExitedCleanly() const {
  if (killed_ > 0) return false;
  for (const auto& c : children_) {
    if (c.running) return false;
    const bool ok =
        (WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0) ||
        (shutdown_signal_ != 0 && WIFSIGNALED(c.status) && WTERMSIG(c.status) == shutdown_signal_);
    if (!ok) return false;
  }
  return true;
}

}  // namespace pkm::cli
