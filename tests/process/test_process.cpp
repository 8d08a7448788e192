// pkm::process against the kernel's own account: exit statuses as waitpid reports them, output
// as /bin/sh wrote it, and what /proc says about our children (no zombie, no process left).

#include "pkm/process/process.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "proc_children.hpp"

#include "pkm/process/child_set.hpp"

namespace pkm::process {
namespace {

using namespace std::chrono_literals;

Options shell(const std::string& script) {
  Options o;
  o.argv = {"/bin/sh", "-c", script};
  return o;
}

// The children of this process per /proc (pid -> state letter), read independently of the
// library.
std::map<pid_t, char> procChildren() {
  return test::childrenOf(getpid());
}

// Reaped: waitpid knows no such child of ours, and /proc has no entry for it.
bool reapedAndGone(pid_t pid) {
  errno = 0;
  const bool echild = waitpid(pid, nullptr, WNOHANG) == -1 && errno == ECHILD;
  return echild && !procChildren().contains(pid);
}

TEST(Process, CapturesOutputAndTheExitStatus) {
  Process p(shell("echo hi; echo oops >&2; printf partial; exit 3"));
  const auto status = p.wait(10s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 3);
  EXPECT_EQ(exitCode(*status), 3);
  EXPECT_EQ(describeStatus(*status), "exit status 3");
  EXPECT_EQ(p.out(), "hi\npartial");
  EXPECT_EQ(p.err(), "oops\n");
  EXPECT_FALSE(p.running());
  EXPECT_TRUE(reapedAndGone(p.pid()));
}

TEST(Process, KillNineOneChildLeavesTheOtherRunning) {
  Process a(shell("echo ready; exec sleep 1000"));
  Process b(shell("echo ready; exec sleep 1000"));
  ASSERT_TRUE(a.readUntil("ready", 10s)) << a.out() << a.err();
  ASSERT_TRUE(b.readUntil("ready", 10s));
  const int status = a.kill9();
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGKILL);
  EXPECT_EQ(describeStatus(status), "killed by SIGKILL");
  EXPECT_EQ(exitCode(status), 128 + SIGKILL);
  EXPECT_TRUE(reapedAndGone(a.pid()));
  EXPECT_TRUE(b.running());
  EXPECT_EQ(procChildren().count(b.pid()), 1u);
}

TEST(Process, WaitTimesOutOnAChildThatDoesNotExit) {
  Process p(shell("exec sleep 1000"));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(p.wait(200ms).has_value());
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, 200ms);
  EXPECT_LT(waited, 5s);
  EXPECT_TRUE(p.running());
  EXPECT_FALSE(p.status().has_value());
}

TEST(Process, TheDestructorKillsAndReapsNoZombieLeft) {
  pid_t pid = -1;
  {
    Process p(shell("exec sleep 1000"));
    pid = p.pid();
    ASSERT_EQ(procChildren().count(pid), 1u);
  }
  EXPECT_TRUE(reapedAndGone(pid));
  // And one that exited on its own but was never waited for: a zombie until the destructor.
  {
    Process p(shell("exit 0"));
    pid = p.pid();
    // /proc shows it as a zombie once it has exited; bounded, by the pidfd-backed wait of a
    // second child that exits after it (no sleep).
    Process later(shell("exit 0"));
    ASSERT_TRUE(later.wait(10s).has_value());
  }
  EXPECT_TRUE(reapedAndGone(pid));
  for (const auto& [child, state] : procChildren()) {
    ADD_FAILURE() << "child " << child << " left in state " << state;
  }
}

TEST(Process, StopSendsTheSignalAndKillsAfterTheGrace) {
  Options polite = shell("trap 'exit 7' TERM; echo ready; while :; do sleep 0.05; done");
  polite.own_process_group = true;  // the loop's sleep goes with it
  Process p(polite);
  ASSERT_TRUE(p.readUntil("ready", 10s));
  const int s = p.stop(SIGTERM, 10s);
  EXPECT_TRUE(WIFEXITED(s));
  EXPECT_EQ(WEXITSTATUS(s), 7);

  Options stubborn = shell("trap '' TERM; echo ready; while :; do sleep 0.05; done");
  stubborn.own_process_group = true;
  Process q(stubborn);
  ASSERT_TRUE(q.readUntil("ready", 10s));
  const int t = q.stop(SIGTERM, 300ms);
  EXPECT_TRUE(WIFSIGNALED(t));
  EXPECT_EQ(WTERMSIG(t), SIGKILL);
  EXPECT_TRUE(reapedAndGone(q.pid()));
}

TEST(Process, AChildDiesWithItsParent) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const int status = runForked([&]() -> int {
    Process p(shell("exec sleep 1000"));
    const pid_t pid = p.pid();
    const bool sent = write(fds[1], &pid, sizeof pid) == static_cast<ssize_t>(sizeof pid);
    _exit(sent ? 0 : 1);  // no destructor: only the parent-death signal can end the sleep
  });
  close(fds[1]);
  ASSERT_EQ(exitCode(status), 0);
  pid_t grandchild = -1;
  ASSERT_EQ(read(fds[0], &grandchild, sizeof grandchild), static_cast<ssize_t>(sizeof grandchild));
  close(fds[0]);
  // Not our child (reparented on its parent's exit): its end seen through a pidfd.
  const int pidfd = static_cast<int>(syscall(SYS_pidfd_open, grandchild, 0));
  if (pidfd < 0) {
    EXPECT_EQ(errno, ESRCH);  // already gone and reaped
  } else {
    pollfd p{pidfd, POLLIN, 0};
    EXPECT_EQ(poll(&p, 1, 10000), 1) << "pid " << grandchild << " outlived its parent";
    close(pidfd);
  }
}

TEST(Process, AnExecFailureIsExitStatus127WithTheReason) {
  Options o;
  o.argv = {"/nonexistent/pkm-no-such-binary"};
  Process p(o);
  const auto s = p.wait(10s);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(exitCode(*s), 127);
  EXPECT_NE(p.err().find("cannot execute /nonexistent/pkm-no-such-binary"), std::string::npos)
      << p.err();
}

TEST(Process, ArgumentsAndEnvironmentReachTheChild) {
  Options o;
  o.argv = {"/bin/sh", "-c", "printf '%s|%s|%s' \"$1\" \"$PKM_TEST_A\" \"$HOME\"", "sh",
            "an arg with spaces"};
  o.env = {"PKM_TEST_A=42", "HOME=/pkm-home"};
  Process p(o);
  ASSERT_TRUE(p.wait(10s).has_value());
  EXPECT_EQ(p.out(), "an arg with spaces|42|/pkm-home");
}

TEST(Process, StdinIsDevNull) {
  Process p(shell("cat; echo end"));
  ASSERT_TRUE(p.wait(10s).has_value());
  EXPECT_EQ(p.out(), "end\n");
}

TEST(Process, OutputToALogFileIsAppended) {
  const std::string log = "/tmp/pkm-test-process-" + std::to_string(getpid()) + ".log";
  std::ofstream(log) << "before\n";
  Options o = shell("echo out; echo err >&2");
  o.output = Options::Output::kFile;
  o.log_file = log;
  Process p(o);
  ASSERT_TRUE(p.wait(10s).has_value());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "before\nout\nerr\n");
  EXPECT_TRUE(p.out().empty());
  std::remove(log.c_str());
}

TEST(Process, ReadLinesAndTakeLines) {
  Process p(shell("echo one; echo two; printf three"));
  ASSERT_TRUE(p.readLines(2, 10s));
  ASSERT_TRUE(p.wait(10s).has_value());
  EXPECT_EQ(p.takeLines(Stream::kOut, false), (std::vector<std::string>{"one\n", "two\n"}));
  EXPECT_EQ(p.takeLines(Stream::kOut, true), (std::vector<std::string>{"three\n"}));
  EXPECT_TRUE(p.out().empty());
}

TEST(Process, RunForkedReturnsTheBodysStatus) {
  const int s = runForked([] { return 5; });
  EXPECT_TRUE(WIFEXITED(s));
  EXPECT_EQ(WEXITSTATUS(s), 5);
  EXPECT_EQ(exitCode(runForked([]() -> int { throw std::runtime_error("x"); })), 125);
}

TEST(Process, FindExecutableSearchesPath) {
  EXPECT_EQ(findExecutable("/bin/sh"), "/bin/sh");
  const std::string sh = findExecutable("sh");
  ASSERT_FALSE(sh.empty());
  EXPECT_EQ(access(sh.c_str(), X_OK), 0);
  EXPECT_EQ(findExecutable("pkm-no-such-binary-anywhere"), "");
}

// The supervisor. Its constructor blocks SIGINT / SIGTERM / SIGHUP / SIGCHLD for this thread
// (they go to its signalfd): last in this file, by name order too.
TEST(ZChildSet, PrefixesOutputReportsExitsAndKillsWhatDoesNotStop) {
  std::vector<pid_t> killed;
  std::string out, err;
  pid_t stubborn_pid = -1;
  {
    ChildSet set;
    set.setAfterKill([&](const std::vector<pid_t>& pids) { killed = pids; });
    set.setOutput([&](const std::string& text, bool to_err) { (to_err ? err : out) += text; });
    set.start({"quick", "/bin/sh", {"-c", "echo one; echo two >&2; printf three; exit 4"}});
    stubborn_pid = set.start(
        {"stubborn", "/bin/sh", {"-c", "trap '' TERM; echo ready; while :; do sleep 0.05; done"}});
    ChildEvent e;
    for (int i = 0; i < 100 && e.kind != ChildEvent::kExited; ++i) e = set.pump(100ms);
    ASSERT_EQ(e.kind, ChildEvent::kExited);
    EXPECT_EQ(e.name, "quick");
    EXPECT_EQ(exitCode(e.status), 4);
    EXPECT_EQ(set.running(), 1);
    // Its lines, prefixed, the partial last one completed, before the news of its exit.
    const auto one = out.find("[quick] one\n"), three = out.find("[quick] three\n");
    EXPECT_TRUE(one != std::string::npos && three != std::string::npos && one < three) << out;
    EXPECT_NE(err.find("[quick] two\n"), std::string::npos) << err;
    // The stubborn one ignores SIGTERM once it has said so.
    for (int i = 0; i < 100 && out.find("[stubborn] ready\n") == std::string::npos; ++i) {
      set.pump(100ms);
    }
    ASSERT_NE(out.find("[stubborn] ready\n"), std::string::npos) << out;
    EXPECT_EQ(set.shutdown(SIGTERM, 300ms), 1);  // the stubborn one had to be killed
    EXPECT_EQ(set.running(), 0);
    EXPECT_FALSE(set.allExitedCleanly());
    EXPECT_EQ(killed, std::vector<pid_t>{stubborn_pid});
    EXPECT_NE(err.find("[launch] stubborn did not stop in time: SIGKILL\n"), std::string::npos)
        << err;
  }
  EXPECT_TRUE(reapedAndGone(stubborn_pid));
  EXPECT_TRUE(procChildren().empty());
}

TEST(ZChildSet, TheDestructorKillsAndReapsRunningChildren) {
  std::vector<pid_t> pids;
  {
    ChildSet set;
    pids.push_back(set.start({"a", "/bin/sleep", {"1000"}}));
    pids.push_back(set.start({"b", "/bin/sleep", {"1000"}}));
    EXPECT_EQ(set.running(), 2);
  }
  for (pid_t p : pids) EXPECT_TRUE(reapedAndGone(p)) << p;
}

}  // namespace
}  // namespace pkm::process
