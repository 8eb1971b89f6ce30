#pragma once
// A headless Chromium driven over the DevTools protocol on a pipe (--remote-debugging-pipe), for
// browser tests of the HTML reports: load a page, evaluate JavaScript in it, collect its console
// errors and failed loads, take a screenshot. C++17, POSIX and nlohmann's JSON only.
//
// Protocol: https://chromedevtools.github.io/devtools-protocol/ (JSON messages, each terminated
// by a NUL byte, the browser reading fd 3 and writing fd 4). Not thread-safe: one thread drives
// one browser.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

extern char** environ;  // the program declares it, as POSIX asks

namespace meshgrasp::testing {

class HeadlessChromium {
 public:
  /// Starts `binary` headless with a fresh profile in a temporary directory and attaches to its
  /// page. `timeout_s` bounds every wait on the browser (start, each command, each page load).
  /// Throws std::runtime_error, naming the binary, when it is missing, exits, or does not answer.
  explicit HeadlessChromium(const std::string& binary = "/usr/bin/chromium", double timeout_s = 60)
      : binary_(binary) {
    SetTimeout(timeout_s);
    try {
      Launch();
      Attach();
    } catch (...) {
      Shutdown();
      throw;
    }
  }

  /// Closes the browser (Browser.close, then SIGKILL to its process group after a grace period),
  /// reaps it and removes the temporary profile.
  ~HeadlessChromium() { Shutdown(); }

  HeadlessChromium(const HeadlessChromium&) = delete;
  HeadlessChromium& operator=(const HeadlessChromium&) = delete;

  /// Whether `binary` is an executable file.
  static bool Available(const std::string& binary = "/usr/bin/chromium") {
    struct stat info {};
    return ::stat(binary.c_str(), &info) == 0 && S_ISREG(info.st_mode) &&
           ::access(binary.c_str(), X_OK) == 0;
  }

  /// The bound on each later wait, in seconds (> 0).
  void SetTimeout(double timeout_s) {
    if (!(timeout_s > 0)) {
      throw std::invalid_argument("HeadlessChromium: timeout_s must be > 0, got " +
                                  std::to_string(timeout_s));
    }
    timeout_ =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  }

  /// Sends `method` to the page and returns the response's "result". Throws on an error
  /// response, on timeout and when the browser has gone. Events read meanwhile are stored.
  nlohmann::json Send(const std::string& method, nlohmann::json params = nlohmann::json::object()) {
    return Command(method, std::move(params), session_id_);
  }

  /// Loads `url` and waits for its load event (images and scripts done). Throws when the page
  /// cannot be loaded (a missing file, say) or does not finish within the timeout.
  void Navigate(const std::string& url) {
    const size_t loads_before = CountPageEvents("Page.loadEventFired");
    const nlohmann::json result = Send("Page.navigate", {{"url", url}});
    const std::string error = result.value("errorText", "");
    // A failed load still ends in Chromium's error page and its load event; waiting for that
    // too means the next command finds a settled page instead of "Not attached to an active
    // page".
    const Clock::time_point deadline = Clock::now() + timeout_;
    try {
      while (CountPageEvents("Page.loadEventFired") == loads_before) {
        ReadUntil([](const nlohmann::json&) { return true; }, deadline, "load event of " + url);
      }
    } catch (const std::runtime_error&) {
      if (error.empty()) throw;
    }
    if (!error.empty()) {
      throw std::runtime_error("HeadlessChromium: cannot load " + url + ": " + error);
    }
  }

  /// The value of a JavaScript expression (a promise is awaited), as JSON: undefined is null.
  /// Throws with the exception's text when the expression throws or its promise rejects.
  nlohmann::json Evaluate(const std::string& expression) {
    const nlohmann::json result =
        Send("Runtime.evaluate",
             {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
    if (result.contains("exceptionDetails")) {
      throw std::runtime_error("HeadlessChromium: JavaScript threw " +
                               DescribeException(result["exceptionDetails"]) + " evaluating " +
                               Shorten(expression));
    }
    return result.value("result", nlohmann::json::object()).value("value", nlohmann::json(nullptr));
  }

  /// Every error the page reported in the events read so far (each Send reads up to its own
  /// response, so call this after a Navigate or Evaluate): console.error and console.assert
  /// calls, uncaught exceptions, and error log entries, which include failed resource loads. One
  /// line each: what, text, and where.
  std::vector<std::string> ConsoleErrors() const {
    std::vector<std::string> errors;
    for (const nlohmann::json& event : events_) {
      const std::string method = event.value("method", "");
      const nlohmann::json params = event.value("params", nlohmann::json::object());
      if (method == "Runtime.consoleAPICalled") {
        const std::string type = params.value("type", "");
        if (type != "error" && type != "assert") continue;
        std::string text;
        for (const nlohmann::json& argument : params.value("args", nlohmann::json::array())) {
          text += (text.empty() ? "" : " ") + DescribeRemoteObject(argument);
        }
        std::string where;
        const nlohmann::json frames = params.value("stackTrace", nlohmann::json::object())
                                          .value("callFrames", nlohmann::json::array());
        if (!frames.empty()) where = Location(frames[0]);
        errors.push_back(OneLine("console." + type + ": " + text + where));
      } else if (method == "Runtime.exceptionThrown") {
        errors.push_back(
            OneLine("exception: " +
                    DescribeException(params.value("exceptionDetails", nlohmann::json::object()))));
      } else if (method == "Log.entryAdded") {
        const nlohmann::json entry = params.value("entry", nlohmann::json::object());
        if (entry.value("level", "") != "error") continue;
        errors.push_back(OneLine("log error (" + entry.value("source", "") +
                                 "): " + entry.value("text", "") + Location(entry)));
      }
    }
    return errors;
  }

  /// The whole page (beyond the viewport too) as PNG file bytes.
  std::vector<unsigned char> ScreenshotPng() {
    const nlohmann::json result =
        Send("Page.captureScreenshot", {{"format", "png"}, {"captureBeyondViewport", true}});
    return DecodeBase64(result.at("data").get<std::string>());
  }

  /// Every event read so far, in order, as the browser sent it.
  const std::vector<nlohmann::json>& events() const { return events_; }
  /// The browser's process id, which is also its process group's; -1 once it has been reaped.
  pid_t pid() const { return pid_; }
  /// The temporary directory of the profile and the browser's stderr log.
  const std::string& temp_dir() const { return dir_; }

 private:
  using Clock = std::chrono::steady_clock;

  void Launch() {
    if (!Available(binary_)) {
      throw std::runtime_error("HeadlessChromium: no executable at " + binary_ +
                               " (Debian: apt-get install chromium)");
    }
    std::string dir_template = "/tmp/meshgrasp_chromium_XXXXXX";
    if (::mkdtemp(dir_template.data()) == nullptr) {
      throw std::runtime_error(std::string("HeadlessChromium: mkdtemp failed: ") +
                               std::strerror(errno));
    }
    dir_ = dir_template;
    log_path_ = dir_ + "/stderr.log";
    const std::vector<std::string> arguments = {
        binary_,
        "--headless=new",
        "--remote-debugging-pipe",
        // Chromium refuses to run as root with its sandbox, and containers lack the namespaces
        // the sandbox needs.
        "--no-sandbox",
        "--disable-gpu",
        // Containers often give /dev/shm only 64 MiB, which a large screenshot exhausts.
        "--disable-dev-shm-usage",
        "--no-first-run",
        "--no-default-browser-check",
        "--allow-file-access-from-files",
        // No background downloads, keyring or sound: nothing runs but the page under test.
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-extensions",
        "--disable-sync",
        "--password-store=basic",
        "--use-mock-keychain",
        "--mute-audio",
        // Screenshots show the page, not a scrollbar of platform-dependent width.
        "--hide-scrollbars",
        "--user-data-dir=" + dir_ + "/profile",
        "--window-size=1280,2000",
        "about:blank",
    };
    std::vector<char*> argv;
    for (const std::string& argument : arguments) {
      argv.push_back(const_cast<char*>(argument.c_str()));
    }
    argv.push_back(nullptr);
    // Chromium and its crash handler write beside the profile too (~/.config/chromium/Crash
    // Reports, ~/.pki, ~/.cache): a home of its own keeps all of it in the temporary directory.
    const std::string home = dir_ + "/home";
    const std::vector<std::string> own_variables = {"HOME=" + home,
                                                    "XDG_CONFIG_HOME=" + home + "/.config",
                                                    "XDG_CACHE_HOME=" + home + "/.cache"};
    std::vector<char*> envp;
    for (char** variable = environ; *variable != nullptr; ++variable) {
      const std::string name(*variable, std::strcspn(*variable, "="));
      if (name != "HOME" && name != "XDG_CONFIG_HOME" && name != "XDG_CACHE_HOME") {
        envp.push_back(*variable);
      }
    }
    for (const std::string& variable : own_variables) {
      envp.push_back(const_cast<char*>(variable.c_str()));
    }
    envp.push_back(nullptr);

    int to_browser[2] = {-1, -1};
    int from_browser[2] = {-1, -1};
    if (::pipe(to_browser) != 0 || ::pipe(from_browser) != 0) {
      CloseAll({to_browser[0], to_browser[1], from_browser[0], from_browser[1]});
      throw std::runtime_error(std::string("HeadlessChromium: pipe failed: ") +
                               std::strerror(errno));
    }
    // No other child of this process may inherit the protocol pipes: a copy of the write end
    // would keep the browser's input open after this object is gone.
    for (int fd : {to_browser[0], to_browser[1], from_browser[0], from_browser[1]}) {
      ::fcntl(fd, F_SETFD, FD_CLOEXEC);
    }
    const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    const int log_fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    const pid_t pid = ::fork();
    if (pid == 0) {
      // Only async-signal-safe calls from here to exec.
      ::setpgid(0, 0);
      // Move the browser's ends above 4 first: dup2 onto 3 or 4 could otherwise close the other.
      const int in = ::fcntl(to_browser[0], F_DUPFD, 10);
      const int out = ::fcntl(from_browser[1], F_DUPFD, 10);
      if (null_fd >= 0) ::dup2(null_fd, 0);
      if (log_fd >= 0) {
        ::dup2(log_fd, 1);
        ::dup2(log_fd, 2);
      }
      if (in < 0 || out < 0 || ::dup2(in, 3) != 3 || ::dup2(out, 4) != 4) ::_exit(126);
      ::close(in);
      ::close(out);
      ::execve(argv[0], argv.data(), envp.data());
      static const char kMessage[] = "HeadlessChromium: execve failed\n";
      if (::write(2, kMessage, sizeof(kMessage) - 1) < 0) ::_exit(127);
      ::_exit(127);
    }
    const int fork_errno = errno;
    CloseAll({to_browser[0], from_browser[1], null_fd, log_fd});
    if (pid < 0) {
      CloseAll({to_browser[1], from_browser[0]});
      throw std::runtime_error(std::string("HeadlessChromium: fork failed: ") +
                               std::strerror(fork_errno));
    }
    // Also here, so that the group exists before any kill(-pid); EACCES once the child has
    // exec'd means it has already done so itself.
    ::setpgid(pid, pid);
    pid_ = pid;
    to_fd_ = to_browser[1];
    from_fd_ = from_browser[0];
    // Non-blocking, so that poll() bounds every wait, the writes included.
    ::fcntl(to_fd_, F_SETFL, ::fcntl(to_fd_, F_GETFL) | O_NONBLOCK);
    ::fcntl(from_fd_, F_SETFL, ::fcntl(from_fd_, F_GETFL) | O_NONBLOCK);
  }

  // Attaches to the page the browser opened (or a new one) with a flat session, so that page
  // commands go down the same pipe with a sessionId.
  void Attach() {
    const nlohmann::json targets = Command("Target.getTargets", nlohmann::json::object(), "");
    std::string target_id;
    // Chromium also lists its own browser_ui pages (chrome://...-top-chrome), of another type.
    for (const nlohmann::json& target : targets.value("targetInfos", nlohmann::json::array())) {
      if (target.value("type", "") == "page") {
        target_id = target.value("targetId", "");
        break;
      }
    }
    if (target_id.empty()) {
      target_id = Command("Target.createTarget", {{"url", "about:blank"}}, "")
                      .at("targetId")
                      .get<std::string>();
    }
    session_id_ = Command("Target.attachToTarget", {{"targetId", target_id}, {"flatten", true}}, "")
                      .at("sessionId")
                      .get<std::string>();
    // Log carries the failed resource loads; Runtime the console and exceptions.
    for (const char* method : {"Page.enable", "Runtime.enable", "Log.enable"}) Send(method);
  }

  nlohmann::json Command(const std::string& method, nlohmann::json params,
                         const std::string& session_id) {
    const Clock::time_point deadline = Clock::now() + timeout_;
    const int id = ++next_id_;
    nlohmann::json message = {{"id", id}, {"method", method}, {"params", std::move(params)}};
    if (!session_id.empty()) message["sessionId"] = session_id;
    WriteMessage(message.dump(), deadline, method);
    const nlohmann::json response = ReadUntil(
        [id](const nlohmann::json& reply) {
          return reply.contains("id") && reply["id"].is_number() && reply["id"].get<int>() == id;
        },
        deadline, "answer to " + method);
    if (response.contains("error")) {
      throw std::runtime_error("HeadlessChromium: " + method +
                               " failed: " + response["error"].dump());
    }
    return response.value("result", nlohmann::json::object());
  }

  void WriteMessage(std::string text, Clock::time_point deadline, const std::string& what) {
    if (to_fd_ < 0) throw std::runtime_error(Gone("is not running, sending " + what));
    text.push_back('\0');
    // A browser that has exited closes its end: block SIGPIPE for this thread so that the write
    // fails with EPIPE instead of killing the test, and drop the signal it leaves pending.
    sigset_t pipe_signal;
    sigset_t old_mask;
    sigemptyset(&pipe_signal);
    sigaddset(&pipe_signal, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    const bool was_pending = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_signal, &old_mask);
    size_t written = 0;
    int error = 0;
    while (written < text.size()) {
      const ssize_t count = ::write(to_fd_, text.data() + written, text.size() - written);
      if (count > 0) {
        written += static_cast<size_t>(count);
        continue;
      }
      if (count < 0 && errno == EINTR) continue;
      if (count < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
        error = errno;
        break;
      }
      pollfd ready{to_fd_, POLLOUT, 0};
      const int remaining_ms = RemainingMs(deadline);
      if (remaining_ms <= 0 ||
          (::poll(&ready, 1, remaining_ms) == 0 && RemainingMs(deadline) <= 0)) {
        error = ETIMEDOUT;
        break;
      }
    }
    if (error == EPIPE && !was_pending) {
      const timespec no_wait{0, 0};
      sigtimedwait(&pipe_signal, nullptr, &no_wait);
    }
    pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
    if (error == EPIPE) throw std::runtime_error(Gone("closed its input, sending " + what));
    if (error == ETIMEDOUT) {
      throw std::runtime_error("HeadlessChromium: " + binary_ + " took no input within " +
                               TimeoutText() + ", sending " + what);
    }
    if (error != 0) {
      throw std::runtime_error("HeadlessChromium: write to " + binary_ + " failed, sending " +
                               what + ": " + std::strerror(error));
    }
  }

  // Reads messages, storing the events, until `done` accepts one, which it returns.
  template <typename Done>
  nlohmann::json ReadUntil(Done done, Clock::time_point deadline, const std::string& what) {
    for (;;) {
      const size_t end = buffer_.find('\0');
      if (end != std::string::npos) {
        nlohmann::json message;
        try {
          message = nlohmann::json::parse(buffer_.begin(), buffer_.begin() + end);
        } catch (const nlohmann::json::exception& error) {
          throw std::runtime_error("HeadlessChromium: unreadable message from " + binary_ +
                                   " waiting for " + what + ": " + error.what());
        }
        buffer_.erase(0, end + 1);
        if (message.contains("method")) events_.push_back(message);
        if (done(message)) return message;
        continue;
      }
      if (from_fd_ < 0) throw std::runtime_error(Gone("is not running, waiting for " + what));
      const int remaining_ms = RemainingMs(deadline);
      if (remaining_ms <= 0) {
        throw std::runtime_error("HeadlessChromium: no " + what + " from " + binary_ + " within " +
                                 TimeoutText());
      }
      pollfd ready{from_fd_, POLLIN, 0};
      if (::poll(&ready, 1, remaining_ms) <= 0) continue;  // timeout, or EINTR: check the deadline
      const ssize_t count = ::read(from_fd_, chunk_.data(), chunk_.size());
      if (count > 0) {
        buffer_.append(chunk_.data(), static_cast<size_t>(count));
      } else if (count == 0) {
        throw std::runtime_error(Gone("closed its output, waiting for " + what));
      } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        throw std::runtime_error("HeadlessChromium: read from " + binary_ +
                                 " failed: " + std::strerror(errno));
      }
    }
  }

  size_t CountPageEvents(const std::string& method) const {
    return static_cast<size_t>(
        std::count_if(events_.begin(), events_.end(), [&](const nlohmann::json& event) {
          return event.value("method", "") == method && event.value("sessionId", "") == session_id_;
        }));
  }

  void Shutdown() noexcept {
    if (pid_ > 0) {
      // Asked first: a browser that closes itself also stops its helper processes.
      if (to_fd_ >= 0) {
        try {
          const nlohmann::json close = {{"id", ++next_id_}, {"method", "Browser.close"}};
          WriteMessage(close.dump(), Clock::now() + std::chrono::seconds(1), "Browser.close");
        } catch (...) {
        }
      }
      const bool exited = WaitForExit(Clock::now() + std::chrono::seconds(5));
      // The leader stays a zombie until reaped below, so its group id cannot have been reused:
      // this reaches exactly the helpers still left in the group, and the leader if it hangs.
      ::kill(-pid_, SIGKILL);
      if (!exited) ::kill(pid_, SIGKILL);  // in case it never got its own group
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      pid_ = -1;
    }
    CloseAll({to_fd_, from_fd_});
    to_fd_ = -1;
    from_fd_ = -1;
    if (!dir_.empty()) {
      std::error_code error;
      // Twice: a helper killed a moment ago may still have added a file to the profile.
      if (std::filesystem::remove_all(dir_, error) == static_cast<std::uintmax_t>(-1)) {
        std::filesystem::remove_all(dir_, error);
      }
      dir_.clear();
    }
  }

  // Whether the browser has exited by `deadline`, leaving it unreaped (a zombie).
  bool WaitForExit(Clock::time_point deadline) const {
    for (;;) {
      siginfo_t info{};
      if (::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
          info.si_pid == pid_) {
        return true;
      }
      if (Clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  // Why the browser is gone, how it exited, and the end of what it wrote to stderr.
  std::string Gone(const std::string& what) const {
    std::string message = "HeadlessChromium: " + binary_ + " " + what;
    if (pid_ > 0 && WaitForExit(Clock::now() + std::chrono::milliseconds(500))) {
      siginfo_t info{};
      ::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT);
      message += info.si_code == CLD_EXITED
                     ? "; it exited with status " + std::to_string(info.si_status)
                     : "; it was killed by signal " + std::to_string(info.si_status);
    }
    std::ifstream log(log_path_);
    std::stringstream text;
    text << log.rdbuf();
    std::string tail = text.str();
    if (tail.size() > 2000) tail = "..." + tail.substr(tail.size() - 2000);
    if (!tail.empty()) message += "; its stderr ends:\n" + tail;
    return message;
  }

  std::string TimeoutText() const {
    std::ostringstream text;
    text << std::chrono::duration<double>(timeout_).count() << " s";
    return text.str();
  }

  static int RemainingMs(Clock::time_point deadline) {
    const auto remaining =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    return static_cast<int>(std::clamp<long long>(remaining, 0, 1 << 30));
  }

  static void CloseAll(std::initializer_list<int> fds) {
    for (int fd : fds) {
      if (fd >= 0) ::close(fd);
    }
  }

  static std::string DescribeRemoteObject(const nlohmann::json& object) {
    if (object.contains("value")) {
      const nlohmann::json& value = object["value"];
      return value.is_string() ? value.get<std::string>() : value.dump();
    }
    if (object.contains("unserializableValue")) return object["unserializableValue"].dump();
    return object.value("description", object.value("type", ""));
  }

  static std::string DescribeException(const nlohmann::json& details) {
    // The exception's description is its message and stack; its first line is the message.
    std::string text = details.value("text", "");
    if (details.contains("exception")) {
      std::string message = DescribeRemoteObject(details["exception"]);
      message = message.substr(0, message.find('\n'));
      // Chromium's text is "Uncaught" alone for a throw, but already has the message for a
      // rejected promise.
      if (text.find(message) == std::string::npos) text += (text.empty() ? "" : " ") + message;
    }
    return text + Location(details);
  }

  // " (url:line)" from a call frame, exception details or log entry (0-based lines there).
  static std::string Location(const nlohmann::json& where) {
    const std::string url = where.value("url", "");
    if (url.empty()) return "";
    if (!where.contains("lineNumber")) return " (" + url + ")";
    return " (" + url + ":" + std::to_string(where["lineNumber"].get<long long>() + 1) + ")";
  }

  static std::string OneLine(std::string text) {
    std::replace(text.begin(), text.end(), '\n', ' ');
    std::replace(text.begin(), text.end(), '\r', ' ');
    return text;
  }

  static std::string Shorten(const std::string& text) {
    return OneLine(text.size() <= 200 ? text : text.substr(0, 200) + "...");
  }

  // RFC 4648 base64, as the protocol sends binary data; whitespace is skipped.
  static std::vector<unsigned char> DecodeBase64(const std::string& text) {
    std::vector<unsigned char> bytes;
    bytes.reserve(text.size() / 4 * 3);
    unsigned int bits = 0;
    int bit_count = 0;
    for (const char c : text) {
      int value = -1;
      if (c >= 'A' && c <= 'Z') value = c - 'A';
      if (c >= 'a' && c <= 'z') value = c - 'a' + 26;
      if (c >= '0' && c <= '9') value = c - '0' + 52;
      if (c == '+') value = 62;
      if (c == '/') value = 63;
      if (c == '=') break;
      if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
      if (value < 0) {
        throw std::runtime_error("HeadlessChromium: not base64: character " +
                                 std::to_string(static_cast<int>(c)));
      }
      bits = ((bits << 6) | static_cast<unsigned int>(value)) & 0xFFFFFFu;
      bit_count += 6;
      if (bit_count >= 8) {
        bit_count -= 8;
        bytes.push_back(static_cast<unsigned char>((bits >> bit_count) & 0xFF));
      }
    }
    return bytes;
  }

  std::string binary_;
  Clock::duration timeout_{};
  std::string dir_;
  std::string log_path_;
  pid_t pid_ = -1;
  int to_fd_ = -1;    ///< the browser's fd 3: commands
  int from_fd_ = -1;  ///< the browser's fd 4: responses and events
  int next_id_ = 0;
  std::string session_id_;
  std::string buffer_;  ///< bytes read, not yet a whole message
  std::vector<char> chunk_ = std::vector<char>(1 << 16);
  std::vector<nlohmann::json> events_;
};

}  // namespace meshgrasp::testing
