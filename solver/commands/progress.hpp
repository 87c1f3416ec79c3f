// Progress on stderr: a live line on a terminal, a line every 5% in a pipe.
#pragma once
#include <unistd.h>

#include <chrono>
#include <cstdio>

namespace ff {

class progress {
 public:
  // total steps to run after step `first` (a restart's), of dt each.
  progress(int total, double dt, bool quiet, int first = 0)
      : total_(total),
        first_(first),
        dt_(dt),
        quiet_(quiet),
        tty_(isatty(2)),
        t0_(clock::now()),
        last_(t0_) {}
  void update(int step) {
    if (quiet_) return;
    const auto now = clock::now();
    const bool pct = step * 20 / total_ != (step - 1) * 20 / total_;
    if (tty_ ? (now - last_ < std::chrono::milliseconds(200) && step != total_) : !pct) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const double rate = step / (el > 0 ? el : 1e-9), eta = (total_ - step) / rate;
    std::fprintf(stderr, "%sstep %d/%d  t=%.6f  %.1f steps/s  ETA %.0fs%s", tty_ ? "\r" : "",
                 first_ + step, first_ + total_, (first_ + step) * dt_, rate, eta,
                 tty_ ? "   " : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (!quiet_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  using clock = std::chrono::steady_clock;
  int total_, first_;
  double dt_;
  bool quiet_, tty_;
  clock::time_point t0_, last_;
};

}  // namespace ff
