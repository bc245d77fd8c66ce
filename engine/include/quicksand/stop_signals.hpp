// SIGINT, SIGTERM and SIGHUP during `dem run`: once the run steps, a signal
// asks it to write a checkpoint and stop (exit 128 + the signal); before,
// the command ends at once (a slow or stuck read cannot hold it).
#pragma once
#include <string>

namespace qs {

void install_stop_signals();
bool stop_requested();
int stop_signal();               // the signal that asked, 0 if none
const char* stop_signal_name();  // "SIGINT", ...
// Whether the run steps (from then on a signal is a request to stop).
void set_stepping(bool stepping);
// The run's lock file, removed when a signal ends the command before it steps.
void remember_lock_for_signals(const std::string& path);

}  // namespace qs
