// SIGINT/SIGTERM/SIGUSR1 -> a process-wide stop request; see interrupt.hpp.
#include "vdwsph/interrupt.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <signal.h> // sigaction (POSIX)
#include <stdexcept>
#include <string>

namespace vdw {

namespace {

// Lock-free, hence safe to store from a signal handler.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_stop_signal(int signal) { g_signal.store(signal, std::memory_order_relaxed); }

// A stop as by SIGTERM, unless a stop is already requested (whose signal then stays the cause).
extern "C" void on_stop_request(int) {
  int none = 0;
  g_signal.compare_exchange_strong(none, SIGTERM, std::memory_order_relaxed);
}

} // namespace

void install_signal_handlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  // SA_RESETHAND: the default action is back once the handler runs, so a second signal of the
  // same kind ends the process at once. SA_RESTART: a write(2) in progress is not cut short.
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  for (int s : {SIGINT, SIGTERM})
    if (sigaction(s, &sa, nullptr) != 0)
      throw std::runtime_error("cannot install the handler of signal " + std::to_string(s) + ": " +
                               std::strerror(errno));
  // SIGUSR1 keeps its handler: a repeat must not end a run that is writing its checkpoint.
  sa.sa_handler = on_stop_request;
  sa.sa_flags = SA_RESTART;
  if (sigaction(SIGUSR1, &sa, nullptr) != 0)
    throw std::runtime_error("cannot install the handler of signal " + std::to_string(SIGUSR1) +
                             ": " + std::strerror(errno));
}

int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }

void request_interrupt(int signal) { g_signal.store(signal, std::memory_order_relaxed); }

void clear_interrupt() { g_signal.store(0, std::memory_order_relaxed); }

} // namespace vdw
