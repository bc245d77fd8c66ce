#include "quicksand/stop_signals.hpp"

#include <atomic>
#include <csignal>
#include <cstring>

#include <unistd.h>

namespace qs {

namespace {

std::atomic<int> g_signal{0};
// Set once the run steps: before it there is nothing to checkpoint, and a
// signal ends the command at once (a slow or stuck read cannot hold it).
std::atomic<bool> g_stepping{false};
char g_lock_path[4096] = {};

extern "C" void on_stop_signal(int sig) {
  if (g_stepping.load()) {
    g_signal = sig;
    return;
  }
  static const char msg[] = "dem run: stopped by a signal before the first step (nothing to checkpoint yet)\n";
  (void)!::write(STDERR_FILENO, msg, sizeof(msg) - 1);
  if (g_lock_path[0]) ::unlink(g_lock_path);  // (held by us: no one else removes it)
  ::_exit(128 + sig);
}

}  // namespace

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // (no SA_RESTART: a slow read returns instead of resuming)
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

bool stop_requested() { return g_signal.load() != 0; }

int stop_signal() { return g_signal.load(); }

const char* stop_signal_name() {
  switch (g_signal.load()) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

void set_stepping(bool stepping) { g_stepping = stepping; }

void remember_lock_for_signals(const std::string& path) {
  if (path.size() < sizeof(g_lock_path)) std::memcpy(g_lock_path, path.c_str(), path.size() + 1);
}

}  // namespace qs
