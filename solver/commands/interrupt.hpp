// SIGINT, SIGTERM and SIGUSR1 during a run: the first asks the run to stop after the step under
// way (it then writes a checkpoint and its summary); a second ends the process at once, status
// 128 + the signal, leaving the files as they were (every file is written atomically). Under
// mpirun a signal any rank sees stops every rank after the same step; mpirun passes SIGUSR1 on
// to the ranks and waits for them (status 138), and turns SIGINT and SIGTERM into SIGTERM to the
// ranks with SIGKILL a second later (OpenMPI's status 1; the checkpoints written stay intact).
#pragma once

namespace ff {

void catch_interrupts();           // installs the handlers (run)
int interrupt_signal();            // 0, or the first signal caught
const char* signal_name(int sig);  // "SIGINT", "SIGTERM", "SIGUSR1"

}  // namespace ff
