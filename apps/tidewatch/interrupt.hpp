#pragma once
// SIGINT and SIGTERM for the commands that run over many frames: the first signal asks the command to
// stop after the frame it is working on (it then closes its outputs as valid files, marks the summary
// "interrupted" and exits with 128 + the signal's number); a second signal ends the process at once.
namespace tidewatch::cli {

/// Installs the handlers (idempotent). Commands that do not call it keep the default behaviour.
void install_interrupt_handlers();
/// True once SIGINT or SIGTERM arrived after install_interrupt_handlers().
bool interrupt_requested();
/// The signal that arrived first (0: none).
int interrupt_signal();
/// 128 + interrupt_signal() (130 for SIGINT, 143 for SIGTERM); 0 when none arrived.
int interrupted_exit_code();

}  // namespace tidewatch::cli
