#include "interrupt.hpp"

#include <unistd.h>

#include <csignal>
#include <cstring>

namespace tidewatch::cli {
namespace {

volatile std::sig_atomic_t g_signal = 0;

void on_signal(int signal) {
  if (g_signal == 0) g_signal = signal;
  // From now on the default action applies: a second SIGINT or SIGTERM ends the process at once.
  struct sigaction restore {};
  restore.sa_handler = SIG_DFL;
  sigemptyset(&restore.sa_mask);
  sigaction(SIGINT, &restore, nullptr);
  sigaction(SIGTERM, &restore, nullptr);
  static const char kMessage[] = "\ntidewatch: interrupted: finishing the current frame (signal again to stop at once)\n";
  const ssize_t ignored = write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
  (void)ignored;
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking read returns EINTR and the frame loop sees the request
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool interrupt_requested() { return g_signal != 0; }

int interrupt_signal() { return g_signal; }

int interrupted_exit_code() { return g_signal != 0 ? 128 + g_signal : 0; }

}  // namespace tidewatch::cli
