// The machinery every study shares: parallel evaluation of independent items on threads (--jobs)
// and MPI ranks (mpirun -np K varp <study> ...), resumable after an interruption, with progress on
// a terminal. Results never depend on the thread or rank count: each item is a pure function of its
// index (its seed is derive_seed(study seed, index)) and rows are assembled in index order.
//
// Resume (the Dakota restart idea): while a study runs, every finished item is appended to
// `<out>.partial/<tag>-r<rank>.log` as "index<TAB>row". Rerunning the same command reads those logs
// and evaluates only what is missing; the logs are removed once the study's outputs are committed.
// `<out>.partial/fingerprint` holds the study's configuration: a rerun with another configuration
// is refused.
#pragma once

#include <boost/program_options.hpp>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace varp::study {

namespace po = boost::program_options;

/// The options every study has, with one spelling: --jobs, --seed (and --samples where sampled).
struct CommonStudyOptions {
  int jobs = 0;              // --jobs N: threads per process (0 = all cores)
  std::uint64_t seed = 1;    // --seed S: the study seed
};

/// Adds --jobs and --seed to `opts` (and --samples N with the given default if samples_default > 0).
void add_common_options(po::options_description& opts, std::size_t samples_default = 0);
/// Reads them back (validated: --jobs >= 0, --samples >= 1). Throws ConfigError naming the option.
CommonStudyOptions read_common_options(const po::variables_map& vm);
std::size_t read_samples(const po::variables_map& vm);

/// MPI, when varp was built with it and launched by mpirun; otherwise a single rank.
int mpi_rank();
int mpi_size();
bool is_root();  // rank 0: the rank that writes outputs
/// Call once from main (no-op without MPI or outside mpirun); finalises at exit.
void mpi_init(int* argc, char*** argv);

/// Threads to use for --jobs N (0 = hardware concurrency).
int resolve_jobs(int jobs);

/// Evaluate fn(0..n-1) on `jobs` threads (0 = all cores) of every MPI rank (item i on rank
/// i % size), without logging: for studies whose items are cheap and whose runs are not resumed
/// item by item (varp optimize evaluates one scenario set per call). fn must be deterministic in i;
/// returns the n results in index order on every rank. An exception thrown by fn is rethrown
/// (under MPI: every rank stops).
std::vector<std::string> parallel_map(std::size_t n, int jobs,
                                      const std::function<std::string(std::size_t)>& fn);

/// One resumable, parallel study run.
class Evaluator {
 public:
  /// out: the study's --out; fingerprint: the complete configuration text of the study (anything
  /// that changes results; not --jobs, --quiet or --out). Creates or checks `<out>.partial`.
  /// Throws ConfigError("--out: ...") if a partial run with another fingerprint is there or the
  /// directory cannot be created, std::runtime_error if the fingerprint cannot be written.
  Evaluator(std::string study, std::filesystem::path out, std::string fingerprint, int jobs,
            bool progress);

  /// Evaluate items 0..n-1 with row(i) (one CSV row, no newline; deterministic in i), skipping the
  /// items already logged under `tag`. Returns all n rows in index order on every rank.
  /// An exception thrown by row(i) stops the evaluation and is rethrown (rows finished so far stay
  /// logged).
  std::vector<std::string> run(const std::string& tag, std::size_t n,
                               const std::function<std::string(std::size_t)>& row);

  /// Items evaluated (not resumed) by this process so far.
  std::size_t evaluated() const { return evaluated_; }
  /// Items taken from the partial logs so far.
  std::size_t resumed() const { return resumed_; }

  /// Remove `<out>.partial` (call after the outputs are committed; rank 0 only).
  void finish();

 private:
  /// Create or check `<out>.partial` (rank 0): "" or the error, its first character its kind.
  std::string open_partial(const std::string& fingerprint) const;
  std::string study_;
  std::filesystem::path out_, partial_;
  int jobs_;
  bool progress_;
  std::size_t evaluated_ = 0, resumed_ = 0;
};

}  // namespace varp::study
