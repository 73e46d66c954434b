#pragma once
// `skinlaser <args>` started in the background with its output going to a file, so that a test can read
// the output while it runs, send it a signal, or drive its window.
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace skinlaser::test {

/// `skinlaser <args>` started in the background, its output going to a file (so that the test can send it
/// a signal while it runs).
class BackgroundCli {
 public:
  BackgroundCli(const std::vector<std::string>& args, const std::string& logPath) : m_log(logPath) {
    std::filesystem::remove(logPath);  // an earlier run's output must not be read as this one's
    m_pid = ::fork();
    if (m_pid == 0) {
      const int fd = ::open(logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<std::string> all = {LASER_BINARY};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(LASER_BINARY, argv.data());
      ::_exit(127);
    }
  }
  ~BackgroundCli() {
    if (m_pid > 0) {
      ::kill(m_pid, SIGKILL);
      ::waitpid(m_pid, nullptr, 0);
    }
  }
  std::string output() const {
    std::ifstream f(m_log);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }
  /// Waits until the output contains `text` (false after the timeout or if the process ended).
  bool waitForOutput(const std::string& text, std::chrono::seconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      const bool ended = hasEnded();  // before reading: output written before the end is then in the file
      if (output().find(text) != std::string::npos) return true;
      if (ended) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  /// True once the process has ended (it stays a zombie until `wait` collects its status).
  bool hasEnded() const {
    if (m_pid <= 0) return true;
    siginfo_t info{};
    return ::waitid(P_PID, static_cast<id_t>(m_pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == m_pid;
  }
  void signal(int sig) const { ::kill(m_pid, sig); }
  /// The exit status, or -1 if it did not end within the timeout (then it is killed).
  int wait(std::chrono::seconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      int st = 0;
      if (::waitpid(m_pid, &st, WNOHANG) == m_pid) {
        m_pid = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }

 private:
  std::string m_log;
  pid_t m_pid = -1;
};

}  // namespace skinlaser::test
