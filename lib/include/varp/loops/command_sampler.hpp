// The timing of a sampled-data controller (controller.rate, controller.delay): a zero-order hold
// of the command with a transport delay, as the discrete state a loop carries through a flight.
//
//   sampling instants    t_k = k T, T = 1 / rate (k = 0, 1, ...; k T computed, never accumulated)
//   application instants t_k + delay (delay >= 0, any value, not only multiples of T)
// The command computed at t_k acts from t_k + delay until the next one is applied (zero-order
// hold); an application instant within round-off of a sampling instant is that instant. Before the first application (t < delay) the command of the first sample acts: the
// controller is taken to have run at rest before the flight began. Both kinds of instant are
// events (next_event): every integrator steps onto them exactly, so a field evaluation never mixes
// two held commands within a step. A step that passes one (update at a t beyond a pending
// instant) breaks that contract: update throws std::logic_error naming the instant and the step,
// rather than take the sample late or skip it.
//
// What a loop holds (Value) is its own business (the law's command and the held vector); the
// sampler decides when a new one is computed and when it acts. The commands in flight wait in a
// ring buffer sized once at construction (at most ceil(delay * rate) + 1 are pending at a time,
// one more allows for the rounding of t_k + delay): nothing allocates during a flight.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace varp {

template <class Value>
class CommandSampler {
 public:
  /// Inactive: the continuous controller.
  CommandSampler() = default;
  /// Sampling at `rate` (Hz, > 0) with the command delayed by `delay` (s, >= 0).
  CommandSampler(double rate, double delay)
      : period_(1.0 / rate), delay_(delay),
        ring_(static_cast<std::size_t>(std::ceil(delay * rate)) + 2) {}

  bool active() const { return period_ > 0.0; }
  bool primed() const { return primed_; }
  double period() const { return period_; }
  double delay() const { return delay_; }
  /// The command that acts now (valid once primed).
  const Value& held() const { return held_; }

  /// The first sample, at the start t0 of an integration: v acts at once (and until the first
  /// delayed command arrives); the next sample is the first instant k T after t0.
  void prime(double t0, const Value& v) {
    held_ = v;
    primed_ = true;
    head_ = count_ = 0;
    next_k_ = first_after(t0);
    t_last_ = t0;
  }

  /// The next sampling or application instant strictly after t (+inf when inactive).
  double next_event(double t) const {
    if (!active()) return std::numeric_limits<double>::infinity();
    double e = instant(first_after(t));
    for (std::size_t i = 0; i < count_; ++i) {
      const double a = ring_[(head_ + i) % ring_.size()].at;
      if (a > t && a < e) e = a;
    }
    return e;
  }

  /// At an accepted state at time t: apply the commands whose time has come; if t is a sampling
  /// instant, take the sample (compute() returns the new command) and queue it for t_k + delay
  /// (applied at once when the delay is 0). True when a command was applied (the field changed).
  /// Throws std::logic_error when the step that ended at t passed a sampling or application
  /// instant (the integrator did not stop on next_event).
  template <class Compute>
  bool update(double t, Compute&& compute) {
    if (!primed_) return false;
    if (instant(next_k_) < t) passed("sampling instant t_k = k T", instant(next_k_), t);
    if (count_ > 0 && ring_[head_].at < t) passed("application instant t_k + delay", ring_[head_].at, t);
    bool changed = apply_due(t);
    if (instant(next_k_) <= t) {
      push(application_time(instant(next_k_)), compute());
      next_k_ = first_after(t);
      changed = apply_due(t) || changed;
    }
    t_last_ = t;
    return changed;
  }

 private:
  struct Pending {
    double at = 0.0;  // application time t_k + delay
    Value v{};
  };

  double instant(std::uint64_t k) const { return static_cast<double>(k) * period_; }

  /// The smallest k with k T > t.
  std::uint64_t first_after(double t) const {
    const double guess = std::floor(t / period_) + 1.0;
    std::uint64_t k = guess > 0.0 ? static_cast<std::uint64_t>(guess) : 0;
    while (k > 0 && instant(k - 1) > t) --k;
    while (!(instant(k) > t)) ++k;
    return k;
  }

  /// t_k + delay, on the sampling instant it equals up to round-off when there is one (a delay of
  /// whole periods: k T + m T rounds to within ulps of (k + m) T, either side): the command then
  /// acts from that sampling instant, not one ulp before or after it, which would make a second
  /// event and a step of 1e-16 s.
  double application_time(double tk) const {
    const double at = tk + delay_;
    const double k = std::round(at / period_), near = k * period_;
    return std::fabs(at - near) <= 8.0 * std::numeric_limits<double>::epsilon() * at ? near : at;
  }

  [[noreturn]] void passed(const char* what, double instant_s, double t) const {
    const auto num = [](double x) {  // the shortest text that reads back as x
      char buf[32];
      return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
    };
    throw std::logic_error("CommandSampler: the step from t = " + num(t_last_) + " s to t = " + num(t) +
                           " s (h = " + num(t - t_last_) + " s) passed the " + what + " = " + num(instant_s) +
                           " s (T = " + num(period_) + " s, delay = " + num(delay_) +
                           " s): an integrator must step onto every event of next_event");
  }

  void push(double at, const Value& v) {
    if (count_ == ring_.size())  // cannot happen with the capacity above; refuse rather than drop
      throw std::logic_error("CommandSampler: more commands in flight than the delay allows");
    Pending& p = ring_[(head_ + count_) % ring_.size()];
    p.at = at;
    p.v = v;
    ++count_;
  }

  /// Apply, in order, every queued command due at or before t; true if any was.
  bool apply_due(double t) {
    bool any = false;
    while (count_ > 0 && ring_[head_].at <= t) {
      held_ = ring_[head_].v;
      head_ = (head_ + 1) % ring_.size();
      --count_;
      any = true;
    }
    return any;
  }

  double period_ = 0.0;  // 0 = inactive
  double delay_ = 0.0;
  std::vector<Pending> ring_;
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t next_k_ = 0;  // index of the next sampling instant
  double t_last_ = 0.0;       // the last accepted time (prime, update): where the step began
  bool primed_ = false;
  Value held_{};
};

}  // namespace varp
