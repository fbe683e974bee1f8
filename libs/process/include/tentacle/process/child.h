// Child processes, the one way every Tentacle program starts another: the launcher's supervisor,
// the bus benchmark's simulator and the multi-process tests. fork/exec with the environment
// built before the fork (the child only calls async-signal-safe functions), stdout and stderr
// each inherited, discarded, appended to a file or piped (stderr optionally into the stdout
// pipe), an exec failure reported to the parent as an exception naming the binary and the
// reason (no "exit 127" to puzzle over), signals, a wait with a timeout, and a reap that never
// leaves a zombie: the destructor stops (SIGTERM, then SIGKILL) and reaps a child still running.
// No middleware, no threads of its own.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tentacle::process {

/// How a child ended.
struct ExitStatus {
  bool signaled = false;  ///< killed by `signal` rather than exited with `code`
  int code = 0;
  int signal = 0;

  /// From a waitpid() status.
  static ExitStatus FromWaitStatus(int status);
  /// The shell's convention: the exit code, or 128 + the signal.
  int ShellCode() const { return signaled ? 128 + signal : code; }
  bool success() const { return !signaled && code == 0; }
  /// "exited with status 3", "was killed by signal Terminated".
  std::string Text() const;
};

/// Where one of the child's output streams goes.
enum class Output {
  kInherit,  ///< the parent's
  kNull,     ///< /dev/null
  kFile,     ///< appended to SpawnOptions::stderr_file (stderr only)
  kPipe,     ///< a pipe the parent reads (stdout only; see Child::ReadStdout)
  kStdout,   ///< into whatever stdout goes to (stderr only)
};

struct SpawnOptions {
  std::string path;               ///< the executable (no PATH search)
  std::vector<std::string> args;  ///< argv[1..]
  std::vector<std::string> env;   ///< NAME=value, added to (or replacing in) the environment
  Output stdout_to = Output::kInherit;
  Output stderr_to = Output::kInherit;
  std::string stderr_file;  ///< for stderr_to == kFile; an empty name inherits
  /// The child's stdin is a pipe the parent writes (Child::stdin_fd, CloseStdin); otherwise
  /// it is inherited.
  bool stdin_pipe = false;
  /// The stdout pipe does not block (for a parent that polls several children).
  bool nonblocking_stdout = false;
  /// The child leads its own process group (a Ctrl-C in the terminal reaches only the parent).
  bool own_process_group = false;
  /// Sent to the child when the parent dies (PR_SET_PDEATHSIG); 0: none.
  int parent_death_signal = 0;
};

/// The child could not be started: no such file, not executable, fork or pipe failed.
class SpawnError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Splits a byte stream into lines (without the '\n').
class LineSplitter {
 public:
  using LineCallback = std::function<void(std::string_view)>;
  /// Calls `on_line` for every line completed by `data`.
  void Feed(const char* data, std::size_t size, const LineCallback& on_line);
  /// Calls `on_line` for an unterminated last line, if any.
  void Finish(const LineCallback& on_line);

 private:
  std::string partial_;
};

class Child {
 public:
  /// Starts the child; throws SpawnError ("cannot run /bin/x: No such file or directory").
  explicit Child(const SpawnOptions& options);
  /// Stops (see Stop) and reaps a child still running; closes the pipe.
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  /// Read end of the stdout pipe (-1 without one, or after its end was read).
  int stdout_fd() const { return stdout_fd_; }
  /// Write end of the stdin pipe (-1 without one, or after CloseStdin).
  int stdin_fd() const { return stdin_fd_; }
  /// Closes the stdin pipe: the child reads end of file (a polite "we are done").
  void CloseStdin();

  enum class ReadResult { kLines, kNothing, kEnd };
  /// One read() of the stdout pipe: complete lines go to `on_line`. kNothing: no data now (a
  /// non-blocking pipe); kEnd: the end of the output (the last partial line was delivered and
  /// the pipe closed). May run in another thread than the waits.
  ReadResult ReadStdout(const LineSplitter::LineCallback& on_line);

  /// Sends `signal_number`; false when the child has already been reaped or kill() fails.
  bool Signal(int signal_number);
  /// Reaps the child if it has ended (never blocks).
  std::optional<ExitStatus> Poll();
  /// Waits up to `timeout` for the child to end; nullopt when it still runs.
  std::optional<ExitStatus> Wait(std::chrono::milliseconds timeout);
  /// SIGCONT (a stopped child cannot act on SIGTERM) and SIGTERM, up to `grace` to end, then
  /// SIGKILL; always reaps.
  ExitStatus Stop(std::chrono::milliseconds grace);
  bool running() { return !Poll().has_value(); }
  /// The status once reaped.
  const std::optional<ExitStatus>& status() const { return status_; }

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int stdin_fd_ = -1;
  LineSplitter stdout_lines_;
  std::optional<ExitStatus> status_;
};

}  // namespace tentacle::process
