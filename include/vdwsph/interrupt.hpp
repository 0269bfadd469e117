// A process-wide "please stop" request, set by SIGINT/SIGTERM (or by a test), polled by the
// integrators between steps and by run_case between outputs.
//
// Why a flag and not work in the handler: only a write to a lock-free atomic is async-signal-safe
// (C++20 [support.signal]); the run itself finishes the step it is in, writes its checkpoint and
// returns through ordinary code. The first SIGINT or SIGTERM is caught; the handler then restores
// the default action, so a second Ctrl-C kills the process at once (outputs stay intact: every
// file is replaced atomically, so the previous checkpoint survives a kill during a write).
//
// SIGUSR1 asks for the same stop as SIGTERM (exit status 143) and never kills, however often it
// comes: a batch scheduler's warning before the time limit (SLURM `--signal=B:USR1@120`), and what
// `vdwsph sweep` forwards to its points. A signal to the whole process group (Ctrl-C, a scheduler's
// SIGTERM to the job) has already reached each point; a forwarded SIGTERM would be the second one
// and end the point in the middle of its checkpoint.
#pragma once

namespace vdw {

// Installs the handlers for SIGINT, SIGTERM and SIGUSR1. Throws std::runtime_error when sigaction
// fails.
void install_signal_handlers();

// The signal that asked for the stop (SIGINT, SIGTERM; SIGTERM for a SIGUSR1), or 0 when none did.
int interrupt_signal();
inline bool interrupt_requested() { return interrupt_signal() != 0; }

// As if `signal` had arrived (tests; embedding programs with their own signal handling).
void request_interrupt(int signal);

// Forgets a request (tests; a program that runs several cases and handles each stop itself).
void clear_interrupt();

} // namespace vdw
