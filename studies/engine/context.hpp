// What a study runs in: threads (jobs), MPI ranks, progress on a terminal, and -- when it writes
// to a results directory -- resumability (Dakota's restart idea: finished items are logged in
// `<out>.partial/`, a rerun evaluates only what is missing). Studies evaluate their items through
// Context::map with **typed rows**: a row type is any struct with
//
//   std::string to_text() const;                    // one line, no tab or newline; exact
//   static Row from_text(std::string_view text);    // from_text(r.to_text()) == r
//
// (the codec is used for the resume logs and to gather rows across MPI ranks; a study never
// parses its own rows back). Results never depend on the thread or rank count: item i is a pure
// function of i (its seed derive_seed(study seed, i)) and rows come back in index order.
#pragma once

#include <concepts>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "varp/studies/engine/parallel.hpp"

namespace varp::engine {

template <class Row>
concept RowCodec = requires(const Row& r, std::string_view s) {
  { r.to_text() } -> std::convertible_to<std::string>;
  { Row::from_text(s) } -> std::same_as<Row>;
};

class Context {
 public:
  /// jobs: threads per process (0 = all cores); progress: report on stderr (a terminal only).
  explicit Context(int jobs = 0, bool progress = false) : jobs_(jobs), progress_(progress) {}

  /// Make the study's evaluations resumable under `<out>.partial` (the study's results directory).
  void resume_in(std::filesystem::path out) { resume_dir_ = std::move(out); }

  /// Called by a study before its first map: its name and fingerprint (its complete configuration:
  /// anything that changes results). With resume_in, creates or checks `<out>.partial`: throws
  /// ConfigError("--out: ...") if a partial run with another fingerprint is there.
  void begin(const std::string& study, const std::string& fingerprint);

  /// Evaluate fn(0..n-1) (deterministic in i) in parallel, resumable if resume_in was called
  /// (logged under `tag`), and return the n rows in index order on every rank.
  template <RowCodec Row, class F>
  std::vector<Row> map(const std::string& tag, std::size_t n, F&& fn) {
    const auto text = [&](std::size_t i) { return Row(fn(i)).to_text(); };
    const std::vector<std::string> rows = evaluator_ ? evaluator_->run(tag, n, text) : parallel_map(n, jobs_, text);
    std::vector<Row> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(Row::from_text(r));
    return out;
  }

  /// Remove `<out>.partial` once the outputs are committed (rank 0; no-op without resume_in).
  void finish();

  int jobs() const { return jobs_; }
  int threads() const { return resolve_jobs(jobs_); }
  bool progress() const { return progress_; }
  /// Items evaluated by this process, and taken from the partial logs, so far.
  std::size_t evaluated() const { return evaluator_ ? evaluator_->evaluated() : 0; }
  std::size_t resumed() const { return evaluator_ ? evaluator_->resumed() : 0; }
  int rank() const { return mpi_rank(); }
  int ranks() const { return mpi_size(); }
  bool is_root() const { return engine::is_root(); }

 private:
  int jobs_;
  bool progress_;
  std::optional<std::filesystem::path> resume_dir_;
  std::unique_ptr<Evaluator> evaluator_;
};

}  // namespace varp::engine
