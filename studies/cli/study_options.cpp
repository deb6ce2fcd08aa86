#include "study_options.hpp"

#include <string>

#include "varp/sim/config.hpp"
#include "varp/sim/parameters.hpp"

namespace varp::cli {

// ---------------------------------------------------------------- options

void add_common_options(po::options_description& opts, std::size_t samples_default, const char* samples_doc) {
  opts.add_options()
      ("jobs,j", po::value<int>()->default_value(0)->value_name("N"),
       "threads per process (0 = all cores); results do not depend on it")
      ("seed", po::value<std::uint64_t>()->default_value(1)->value_name("S"),
       "study seed: per-evaluation seeds are derived from it and the evaluation index");
  if (samples_default > 0)
    opts.add_options()("samples", po::value<std::size_t>()->default_value(samples_default)->value_name("N"),
                       samples_doc);
}

CommonStudyOptions read_common_options(const po::variables_map& vm) {
  CommonStudyOptions o;
  if (vm.count("jobs")) o.jobs = vm["jobs"].as<int>();
  if (o.jobs < 0) throw ConfigError("--jobs: must be 0 (all cores) or positive, got " + std::to_string(o.jobs));
  if (vm.count("seed")) o.seed = vm["seed"].as<std::uint64_t>();
  return o;
}

std::size_t read_samples(const po::variables_map& vm) {
  const std::size_t n = vm.count("samples") ? vm["samples"].as<std::size_t>() : 0;
  if (n == 0) throw ConfigError("--samples: must be at least 1, got 0");
  // Negative counts are refused when the command line is read (cli::RunCommand::parse); refuse
  // absurd ones here.
  constexpr std::size_t kMaxSamples = 1000000000;
  if (n > kMaxSamples)
    throw ConfigError("--samples: must be between 1 and " + std::to_string(kMaxSamples) + ", got " +
                      std::to_string(n));
  return n;
}

}  // namespace varp::cli
