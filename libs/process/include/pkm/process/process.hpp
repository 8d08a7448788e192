#pragma once
// One child process: fork + exec with everything prepared before fork (the parent may have
// DDS threads, so the child makes only async-signal-safe calls until it execs), with
// PR_SET_PDEATHSIG (a parent that dies takes it along), optionally a process group of its
// own, stdin from /dev/null, the signal mask and SIGPIPE reset, and its stdout / stderr
// either captured in memory through pipes, appended to a log file, or inherited. Waiting is
// on a pidfd and the pipes with poll (no SIGCHLD, no sleeps), so it works in a process with
// other threads. The destructor kills (SIGKILL) a child still running and reaps it: no
// zombie is left whatever path leaves the scope.

#include <signal.h>
#include <sys/types.h>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pkm::process {

struct Options {
  enum class Output {
    kCapture,  ///< stdout and stderr through pipes, kept in memory (out(), err())
    kFile,     ///< stdout and stderr appended to log_file
    kInherit,  ///< the parent's stdout and stderr
  };
  /// argv[0] is the executable's path (no PATH search; see findExecutable).
  std::vector<std::string> argv;
  /// "NAME=value" entries added to (or replacing those of) the parent's environment.
  std::vector<std::string> env;
  Output output = Output::kCapture;
  std::string log_file;  ///< kFile
  /// The child leads a process group of its own (signal() then reaches its children too).
  bool own_process_group = false;
  /// PR_SET_PDEATHSIG: sent to the child when the parent dies (0: none). The kernel sends it
  /// when the *thread* that started the child exits: start long-lived children from a thread
  /// that lives as long as they should (the main thread).
  int parent_death_signal = SIGKILL;
  /// stdin from /dev/null (no terminal input); false: the parent's.
  bool stdin_null = true;
};

/// The output streams of a captured child.
enum class Stream { kOut, kErr };

/// "exit status 3" / "killed by SIGKILL" for a waitpid status.
std::string describeStatus(int status);
/// The shell's convention: the exit status, or 128 + the signal that killed it.
int exitCode(int status);
/// The path of `name` on $PATH (name itself if it has a '/'); "" if none is executable.
std::string findExecutable(const std::string& name);

class Process {
 public:
  /// Starts the child; throws std::runtime_error if a pipe, the log file or fork fails. An
  /// exec that fails shows as exit status 127 (with "cannot execute PATH" on its stderr).
  explicit Process(Options options);
  /// Kills (SIGKILL; its group with own_process_group) a child still running and reaps it.
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& name() const { return argv0_; }

  /// Reaps the child if it has exited (no wait); true while it runs.
  bool running();
  /// The waitpid status once reaped.
  const std::optional<int>& status() const { return status_; }

  /// kill(2) with sig to the child (its group with own_process_group); false if it is gone.
  bool signal(int sig);
  /// Waits until the child has exited and (captured) its output reached EOF, at most
  /// timeout; the waitpid status, or nullopt on timeout (the child then still runs).
  std::optional<int> wait(std::chrono::milliseconds timeout);
  /// Sends sig, waits up to grace, then SIGKILLs; the waitpid status (always reaped).
  int stop(int sig, std::chrono::milliseconds grace);
  /// SIGKILL and reap; the waitpid status.
  int kill9() { return stop(SIGKILL, std::chrono::milliseconds(0)); }

  // ---- captured output (Output::kCapture) ----
  const std::string& out() const { return out_; }
  const std::string& err() const { return err_; }
  /// Reads output until `needle` is in stdout or stderr (true), EOF of both, or the timeout.
  bool readUntil(const std::string& needle, std::chrono::milliseconds timeout);
  /// Reads until stdout holds `lines` complete lines (true) or EOF / the timeout.
  bool readLines(std::size_t lines, std::chrono::milliseconds timeout);
  /// Reads whatever output arrives within `slice`.
  void pumpFor(std::chrono::milliseconds slice);

  // ---- for a supervisor that polls many children (ChildSet) ----
  /// The read ends of the pipes (-1 once at EOF or not captured) and the pidfd (-1 if the
  /// kernel has none).
  int fd(Stream s) const { return s == Stream::kOut ? out_fd_ : err_fd_; }
  int pidFd() const { return pid_fd_; }
  /// Reads what is available on s without blocking; closes it at EOF.
  void readAvailable(Stream s);
  /// Removes and returns the complete lines of s's buffer (with their '\n'); with
  /// flush_partial (or a partial line above 64 KiB) an incomplete rest too, given a '\n'.
  std::vector<std::string> takeLines(Stream s, bool flush_partial);

 private:
  // One poll over the open pipes and the pidfd until `until`; false on timeout, or when
  // nothing is left to wait for.
  bool pumpOnce(std::chrono::steady_clock::time_point until);
  bool reap(bool block);

  std::string argv0_;
  bool own_group_ = false;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int err_fd_ = -1;
  int pid_fd_ = -1;
  std::optional<int> status_;
  std::string out_, err_;
};

/// Runs body in a forked copy of this process (no exec) and returns its waitpid status; the
/// copy exits with body's return value (a thrown exception: 125). Only for a parent without
/// other threads (a test setting a resource limit for itself, for example).
int runForked(const std::function<int()>& body);

}  // namespace pkm::process
