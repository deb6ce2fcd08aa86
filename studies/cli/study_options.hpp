// The options every study command has, with one spelling: --jobs, --seed (and --samples where
// sampled), read with our own messages.
#pragma once

#include <boost/program_options.hpp>
#include <cstddef>
#include <cstdint>

namespace varp::cli {

namespace po = boost::program_options;

/// The options every study has, with one spelling: --jobs, --seed (and --samples where sampled).
struct CommonStudyOptions {
  int jobs = 0;              // --jobs N: threads per process (0 = all cores)
  std::uint64_t seed = 1;    // --seed S: the study seed
};

/// Adds --jobs and --seed to `opts` (and --samples N with the given default if samples_default > 0,
/// described as samples_doc: say there when it applies to one mode only, e.g. "lhs: ...").
void add_common_options(po::options_description& opts, std::size_t samples_default = 0,
                        const char* samples_doc = "number of samples");
/// Reads them back (validated: --jobs >= 0, --samples >= 1). Throws ConfigError naming the option.
CommonStudyOptions read_common_options(const po::variables_map& vm);
std::size_t read_samples(const po::variables_map& vm);

}  // namespace varp::cli
