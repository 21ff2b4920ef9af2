#pragma once
// SIGTERM (a batch system's warning before it kills a job) only raises a flag; the run checks it
// at the end of each step, writes a restart file and stops with exit code 3.
namespace arena {

void install_termination_handler();
bool termination_requested();

}  // namespace arena
