#pragma once
// A supervisor of named child processes (`pkm launch`'s services): each a process::Process in
// its own process group (so that a terminal's
// Ctrl-C reaches only pkm, which forwards it), with PR_SET_PDEATHSIG so that they get
// SIGTERM even if pkm itself is killed, every line of their stdout / stderr prefixed with
// their name, and signals (SIGINT, SIGTERM, SIGHUP, SIGCHLD) taken through a signalfd by
// the pump. Whatever path leaves the ChildSet (return, exception), the destructor kills the
// groups still running and reaps them; after any SIGKILL it calls the after-kill hook with the
// killed pids (pkm launch: dds::cleanAfterKill, the Fast DDS shared memory they left).
//
// Construct it on the main thread before any other thread exists (the signal mask is
// inherited by threads created later, e.g. by Fast DDS) and start children from that thread.

#include <sys/types.h>

#include <chrono>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pkm/process/process.hpp"

namespace pkm::process {

struct ChildSpec {
  std::string name;  ///< log prefix, "gateway"
  std::string path;  ///< executable
  std::vector<std::string> args;
};

struct ChildEvent {
  enum Kind { kNone, kSignal, kExited, kWake } kind = kNone;
  int signal = 0;    ///< kSignal
  std::string name;  ///< kExited
  int status = 0;    ///< kExited: waitpid status
};

class ChildSet {
 public:
  ChildSet();
  ~ChildSet();
  ChildSet(const ChildSet&) = delete;
  ChildSet& operator=(const ChildSet&) = delete;

  /// fork + exec; throws std::runtime_error if fork or pipe fails (exec failures show as the
  /// child's exit status 127 with a prefixed message).
  pid_t start(const ChildSpec& spec);

  /// Copies the children's output and waits for the next event, at most timeout (kNone).
  ChildEvent pump(std::chrono::milliseconds timeout);
  /// Makes a pump() in progress (or the next) return kWake; any thread.
  void wake();
  /// One line with the "[launch] " prefix on stdout (or stderr), never inside a child's line.
  void log(const std::string& line, bool to_stderr = false);

  /// Sends sig to the process group of every running child.
  void signalAll(int sig);
  int running() const;
  /// Sends sig to all, pumps until every child has exited or grace has passed (a second
  /// SIGINT / SIGTERM cuts it short), then SIGKILLs the rest and cleans shared memory.
  /// Returns the number of children that had to be killed. In stages: first every child not
  /// named in `last`, then those of `last` one name after the other, each stage once the one
  /// before has exited, or after grace / (number of stages) if it has not (all within the one
  /// grace; what is left at its end is killed).
  int shutdown(int sig, std::chrono::milliseconds grace, const std::vector<std::string>& last = {});

  /// True if every child exited with status 0 or by the signal shutdown() sent.
  bool allExitedCleanly() const;

  /// Where the prefixed output and log() lines go instead of stdout / stderr (err: they
  /// would have gone to stderr); called under the output lock, from pump() or log().
  void setOutput(std::function<void(const std::string& text, bool err)> sink) {
    std::lock_guard lock(out_mutex_);
    sink_ = std::move(sink);
  }

  /// Called (on the supervising thread) with the pids of the children it had to SIGKILL.
  void setAfterKill(std::function<void(const std::vector<pid_t>&)> hook) {
    after_kill_ = std::move(hook);
  }

 private:
  struct Child {
    std::string name;
    std::unique_ptr<Process> process;
    pid_t pid = -1;
    bool running = false;
    int status = 0;
  };
  void readFd(Child& c, Stream s);
  void emit(Child& c, Stream s, bool flush_partial);
  void reap();
  void drain(Child& c);
  void killAllNow();
  void writeLocked(int fd, const std::string& s);

  std::vector<Child> children_;
  std::deque<ChildEvent> pending_;
  int signal_fd_ = -1;
  int wake_fd_ = -1;
  int shutdown_signal_ = 0;
  int killed_ = 0;
  mutable std::mutex out_mutex_;
  std::function<void(const std::vector<pid_t>&)> after_kill_;
  std::function<void(const std::string&, bool)> sink_;
};

}  // namespace pkm::process
