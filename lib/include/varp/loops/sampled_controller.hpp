// The discrete state a loop carries for its sampled-data controller (controller.rate,
// controller.delay, sensor.*): the hold of the command (command_sampler.hpp) and the sensor noise
// of the state each sample sees (sensor_noise.hpp). What a sample computes is the loop's own
// (sample_at(seen, t)); when it is computed and when it acts is this class's, the same for every
// plant (ideal_loop.hpp, rotor_loop.hpp).
//
//   inactive (rate 0): the continuous law; no event, no noise (the continuous law sees the true
//                      state);
//   first sample:      at the first state the loop is asked about (held(): the start of an
//                      integration, its observer's first state or first field evaluation);
//   after each step:   update() applies the commands that are due and takes the sample at a
//                      sampling instant, from the state the sensors report.
#pragma once

#include "varp/loops/command_sampler.hpp"
#include "varp/loops/sensor_noise.hpp"

namespace varp {

template <class Sample>
class SampledController {
 public:
  /// Sample at `rate` (Hz; 0 = the continuous law) with the command delayed by `delay` (s) and
  /// the sensor noise `noise` (which needs a rate: the continuous law sees the true state).
  void set(double rate, double delay, const SensorNoise& noise) {
    sampler_ = rate > 0.0 ? CommandSampler<Sample>(rate, delay) : CommandSampler<Sample>();
    noise_ = rate > 0.0 ? noise : SensorNoise();
  }
  bool active() const { return sampler_.active(); }
  /// The next sampling or application instant strictly after t (+inf when inactive).
  double next_event(double t) const { return sampler_.next_event(t); }

  /// The command that acts at t; the first call takes the first sample, at (s, t).
  template <class State, class SampleAt>
  const Sample& held(const State& s, double t, const SampleAt& sample_at) const {
    if (!sampler_.primed()) sampler_.prime(t, sample_at(noise_.seen(s), t));
    return sampler_.held();
  }

  /// At the accepted state s at t (the loop's after_step): the hold's update, a sample at a
  /// sampling instant computed by sample_at(seen, t). True when a command was applied; false
  /// when inactive.
  template <class State, class SampleAt>
  bool update(double t, const State& s, const SampleAt& sample_at) {
    return sampler_.active() && sampler_.update(t, [&] { return sample_at(noise_.seen(s), t); });
  }

 private:
  // Changed by the first evaluation (held) and by update; one thread at a time, like a loop's memo.
  mutable CommandSampler<Sample> sampler_;
  mutable SensorNoise noise_;
};

}  // namespace varp
