// SIGINT and SIGTERM during a run: the first asks the run to stop after the step under way (it
// then writes a checkpoint and its summary); a second ends the process at once, status 128 + the
// signal, leaving the files as they were (every file is written atomically).
#pragma once

namespace ff {

void catch_interrupts();           // installs the handlers (run)
int interrupt_signal();            // 0, or the first signal caught
const char* signal_name(int sig);  // "SIGINT", "SIGTERM"

}  // namespace ff
