#pragma once
// SIGTERM (a batch system's warning before it kills a job), SIGINT (Ctrl-C) and SIGHUP (the
// terminal went away) only raise a flag; the run checks it at the end of each step, writes a
// restart file and run_summary.json (status "interrupted") and stops with exit code 3. A second
// signal of the same kind while the step finishes kills at once (the default action), so that
// pressing Ctrl-C twice still works on a long step. A signal ignored when arena starts (nohup, a
// shell's background job) stays ignored.
namespace arena {

void install_termination_handler();
bool termination_requested();
// "SIGINT", "SIGTERM" or "SIGHUP": the first signal received ("" before any).
const char* termination_signal_name();

}  // namespace arena
