// The chamber's beats (summary.json "beats"): from the diagnostics rows of a run with a
// [chamber] whose rings beat with a period T, one object per beat completed within the rows:
// t_start = (k + phase) T and t_end = t_start + T, end_diastolic_volume (the volume at the
// beat's onset), end_systolic_volume (its least), stroke_volume, ejection_fraction, stroke_work
// (the pressure-volume loop's area, -integral of p dV over the beat: positive when the chamber
// ejects at a higher pressure than it fills) and regurgitant_fraction (the volume that flowed
// back through the loaded sources over the volume ejected).
#pragma once
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

namespace ff {

struct beat_series {
  std::vector<double> t, volume, pressure, outflow, back;
  void add(double tt, double v, double p, double out, double b) {
    if (!std::isfinite(v)) return;  // (p is NaN in a run's first row: the work skips it there)
    t.push_back(tt), volume.push_back(v), pressure.push_back(p), outflow.push_back(out),
        back.push_back(b);
  }
};

inline nlohmann::json beats_of(const beat_series& s, double period, double phase) {
  nlohmann::json out = nlohmann::json::array();
  if (!(period > 0) || s.t.size() < 2) return out;
  const double eps = 1e-9 * period;
  for (long k = long(std::floor(s.t.front() / period - phase - eps)) + 1;; ++k) {
    const double t0 = (double(k) + phase) * period, t1 = t0 + period;
    if (t1 > s.t.back() + eps) break;
    if (t0 < s.t.front() - eps) continue;
    std::size_t a = 0;
    while (a < s.t.size() && s.t[a] < t0 - eps) ++a;
    double esv = s.volume[a], work = 0, ejected = 0, back = 0;
    std::size_t i = a;
    for (; i + 1 < s.t.size() && s.t[i + 1] <= t1 + eps; ++i) {
      const double dt = s.t[i + 1] - s.t[i];
      if (!std::isnan(s.pressure[i] + s.pressure[i + 1]))  // (a run's first row has no p)
        work -= (s.pressure[i] + s.pressure[i + 1]) / 2 * (s.volume[i + 1] - s.volume[i]);
      ejected += dt * (s.outflow[i] + s.outflow[i + 1]) / 2;
      back += dt * (s.back[i] + s.back[i + 1]) / 2;
      esv = std::min(esv, s.volume[i + 1]);
    }
    const double edv = s.volume[a], sv = edv - esv;
    out.push_back({{"t_start", s.t[a]},
                   {"t_end", s.t[i]},
                   {"end_diastolic_volume", edv},
                   {"end_systolic_volume", esv},
                   {"stroke_volume", sv},
                   {"ejection_fraction", edv > 0 ? sv / edv : 0.0},
                   {"stroke_work", work},
                   {"regurgitant_fraction", ejected > 0 ? back / ejected : 0.0}});
  }
  return out;
}

}  // namespace ff
