#include "pkm/process/child_set.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace pkm::process {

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
  children_.clear();
  closeFd(signal_fd_);
  closeFd(wake_fd_);
}

pid_t ChildSet::start(const ChildSpec& spec) {
  Options o;
  o.argv = {spec.path};
  o.argv.insert(o.argv.end(), spec.args.begin(), spec.args.end());
  o.own_process_group = true;       // the terminal's Ctrl-C goes to the supervisor only
  o.parent_death_signal = SIGTERM;  // supervisor killed -> the child is told to stop
  Child c;
  c.name = spec.name;
  c.process = std::make_unique<Process>(std::move(o));
  c.pid = c.process->pid();
  c.running = true;
  children_.push_back(std::move(c));
  return children_.back().pid;
}

void ChildSet::writeLocked(int fd, const std::string& s) {
  if (sink_) {
    sink_(s, fd == STDERR_FILENO);
    return;
  }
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

void ChildSet::emit(Child& c, Stream s, bool flush_partial) {
  const std::string prefix = "[" + c.name + "] ";
  std::string lines;
  for (const auto& line : c.process->takeLines(s, flush_partial)) lines += prefix + line;
  if (lines.empty()) return;
  std::lock_guard lock(out_mutex_);
  writeLocked(s == Stream::kErr ? STDERR_FILENO : STDOUT_FILENO, lines);
}

void ChildSet::readFd(Child& c, Stream s) {
  c.process->readAvailable(s);
  emit(c, s, c.process->fd(s) < 0);
}

void ChildSet::drain(Child& c) {
  readFd(c, Stream::kOut);
  readFd(c, Stream::kErr);
}

void ChildSet::reap() {
  for (auto& c : children_) {
    if (!c.running) continue;
    if (!c.process->running()) {
      const int status = *c.process->status();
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
    // The children's pipes, and their pidfds: an exit is seen even if SIGCHLD went to
    // another thread.
    std::vector<std::pair<Child*, int>> owners;  // 0 stdout, 1 stderr, 2 exit
    for (auto& c : children_) {
      for (const Stream s : {Stream::kOut, Stream::kErr}) {
        if (c.process->fd(s) < 0) continue;
        fds.push_back({c.process->fd(s), POLLIN, 0});
        owners.emplace_back(&c, s == Stream::kOut ? 0 : 1);
      }
      if (c.running && c.process->pidFd() >= 0) {
        fds.push_back({c.process->pidFd(), POLLIN, 0});
        owners.emplace_back(&c, 2);
      }
    }
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(until - Clock::now());
    if (left.count() <= 0) return {};
    const int n = poll(fds.data(), fds.size(), static_cast<int>(left.count()));
    if (n < 0 && errno != EINTR)
      throw std::runtime_error("poll: " + std::string(std::strerror(errno)));
    if (n <= 0) continue;
    bool exited = false;
    for (std::size_t i = 2; i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      const auto [c, what] = owners[i - 2];
      if (what == 2) {
        exited = true;
      } else {
        readFd(*c, what == 0 ? Stream::kOut : Stream::kErr);
      }
    }
    if (exited) reap();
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
    if (c.running) c.process->signal(sig);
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
      if (c.running && stageOf(c) == stage) c.process->signal(sig);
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
  std::vector<pid_t> killed;
  for (auto& c : children_) {
    if (!c.running) continue;
    c.status = c.process->kill9();  // the whole group
    c.running = false;
    drain(c);
    ++killed_;
    killed.push_back(c.pid);
  }
  if (!killed.empty() && after_kill_) after_kill_(killed);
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

}  // namespace pkm::process
