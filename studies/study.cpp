#include "study.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "config.hpp"
#include "output.hpp"

#ifdef VARP_HAVE_MPI
#include <mpi.h>
// Open MPI's handle macros (MPI_COMM_WORLD, MPI_INT, ...) expand to C casts.
#pragma GCC diagnostic ignored "-Wold-style-cast"
#endif

namespace varp::study {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- options

void add_common_options(po::options_description& opts, std::size_t samples_default) {
  opts.add_options()
      ("jobs,j", po::value<int>()->default_value(0)->value_name("N"),
       "threads per process (0 = all cores); results do not depend on it")
      ("seed", po::value<std::uint64_t>()->default_value(1)->value_name("S"),
       "study seed: per-evaluation seeds are derived from it and the evaluation index");
  if (samples_default > 0)
    opts.add_options()("samples", po::value<std::size_t>()->default_value(samples_default)->value_name("N"),
                       "number of samples");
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

int resolve_jobs(int jobs) {
  if (jobs > 0) return jobs;
  const unsigned hc = std::thread::hardware_concurrency();
  return hc ? static_cast<int>(hc) : 1;
}

// ---------------------------------------------------------------- MPI

namespace {
int g_rank = 0, g_size = 1;
#ifdef VARP_HAVE_MPI
bool g_mpi = false;
struct MpiFinalizer {
  ~MpiFinalizer() {
    if (g_mpi) MPI_Finalize();
  }
};
#endif
bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(v)) return true;
  return false;
}
}  // namespace

void mpi_init(int* argc, char*** argv) {
#ifdef VARP_HAVE_MPI
  if (!launched_by_mpirun()) return;
  MPI_Init(argc, argv);
  g_mpi = true;
  static MpiFinalizer finalizer;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
  (void)argc;
  (void)argv;
  if (launched_by_mpirun())
    std::cerr << "varp: warning: launched by mpirun but built without MPI; every rank runs the whole study\n";
#endif
}

int mpi_rank() { return g_rank; }
int mpi_size() { return g_size; }
bool is_root() { return g_rank == 0; }

namespace {

void barrier() {
#ifdef VARP_HAVE_MPI
  if (g_size > 1) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

/// Broadcast rank 0's error message ("" = none) so that every rank stops together.
std::string agree_on_error(const std::string& root_error) {
#ifdef VARP_HAVE_MPI
  if (g_size > 1) {
    int len = static_cast<int>(root_error.size());
    MPI_Bcast(&len, 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string msg(static_cast<std::size_t>(len), '\0');
    if (g_rank == 0) msg = root_error;
    if (len > 0) MPI_Bcast(msg.data(), len, MPI_CHAR, 0, MPI_COMM_WORLD);
    return msg;
  }
#endif
  return root_error;
}

/// Every rank's text, concatenated in rank order, on every rank.
std::string all_gather(const std::string& mine) {
#ifdef VARP_HAVE_MPI
  if (g_size > 1) {
    int len = static_cast<int>(mine.size());
    std::vector<int> lens(static_cast<std::size_t>(g_size)), offs(static_cast<std::size_t>(g_size));
    MPI_Allgather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, MPI_COMM_WORLD);
    int total = 0;
    for (int r = 0; r < g_size; ++r) {
      offs[static_cast<std::size_t>(r)] = total;
      total += lens[static_cast<std::size_t>(r)];
    }
    std::string all(static_cast<std::size_t>(total), '\0');
    MPI_Allgatherv(mine.data(), len, MPI_CHAR, all.data(), lens.data(), offs.data(), MPI_CHAR,
                   MPI_COMM_WORLD);
    return all;
  }
#endif
  return mine;
}

[[noreturn]] void abort_all(const std::string& what) {
#ifdef VARP_HAVE_MPI
  if (g_size > 1) {
    std::cerr << "varp: rank " << g_rank << ": " << what << "\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
#endif
  throw std::runtime_error(what);
}

/// Parse "index<TAB>row\n" lines into rows (first occurrence wins; a truncated or malformed line,
/// as an interrupted write leaves, is ignored).
void read_log_text(const std::string& text, std::vector<std::string>& rows, std::vector<char>& have) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // truncated last line
    const std::size_t tab = text.find('\t', pos);
    if (tab != std::string::npos && tab < nl) {
      const std::string idx = text.substr(pos, tab - pos);
      char* end = nullptr;
      const unsigned long long i = std::strtoull(idx.c_str(), &end, 10);
      if (!idx.empty() && end && *end == '\0' && i < rows.size() && !have[i]) {
        rows[i] = text.substr(tab + 1, nl - tab - 1);
        have[i] = 1;
      }
    }
    pos = nl + 1;
  }
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Cut a log back to its last complete line: appending after a truncated line (an interrupted
/// write) would glue the next record onto it, and a later resume would read the glued line as a
/// (wrong) row of the truncated record's index.
void drop_truncated_line(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(p, ec)) return;
  const std::string text = read_text(p);
  if (text.empty() || text.back() == '\n') return;
  const std::size_t nl = text.rfind('\n');
  fs::resize_file(p, nl == std::string::npos ? 0 : nl + 1, ec);
  if (ec) abort_all("cannot repair '" + p.string() + "': " + ec.message());
}

}  // namespace

// ---------------------------------------------------------------- parallel_map

namespace {

/// Run body(k) for k = 0..count-1 on up to `threads` threads (each takes the next k from a shared
/// counter). After the first exception no new k is started; that exception is returned.
std::exception_ptr run_parallel(std::size_t count, int threads, const std::function<void(std::size_t)>& body) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex mu;
  auto worker = [&] {
    for (;;) {
      if (failed.load()) return;
      const std::size_t k = next.fetch_add(1);
      if (k >= count) return;
      try {
        body(k);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!failed.exchange(true)) first_error = std::current_exception();
        return;
      }
    }
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(std::min<std::size_t>(count, 1 << 20))));
  if (n == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < n; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  return first_error;
}

/// Rethrow e; under MPI with several ranks, abort every rank with its message instead (the other
/// ranks would wait for this one forever).
[[noreturn]] void rethrow_everywhere(std::exception_ptr e) {
  if (g_size > 1) {
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& x) {
      abort_all(x.what());
    }
  }
  std::rethrow_exception(e);
}

}  // namespace

std::vector<std::string> parallel_map(std::size_t n, int jobs,
                                      const std::function<std::string(std::size_t)>& fn) {
  std::vector<std::string> out(n);
  std::vector<std::size_t> mine;
  for (std::size_t i = static_cast<std::size_t>(g_rank); i < n; i += static_cast<std::size_t>(g_size))
    mine.push_back(i);
  // Distinct elements of `out` per item: no lock needed.
  if (const auto e = run_parallel(mine.size(), resolve_jobs(jobs), [&](std::size_t k) { out[mine[k]] = fn(mine[k]); }))
    rethrow_everywhere(e);
  if (g_size > 1) {
    std::string mine_text;
    for (const std::size_t i : mine) mine_text += std::to_string(i) + "\t" + out[i] + "\n";
    std::vector<char> have(n, 0);
    for (const std::size_t i : mine) have[i] = 1;
    read_log_text(all_gather(mine_text), out, have);
  }
  return out;
}

// ---------------------------------------------------------------- Evaluator

Evaluator::Evaluator(std::string study, fs::path out, std::string fingerprint, int jobs, bool progress)
    : study_(std::move(study)), out_(std::move(out)), jobs_(resolve_jobs(jobs)),
      progress_(progress && is_root() && ::isatty(2)) {
  if (!out_.empty() && !out_.has_filename()) out_ = out_.parent_path();  // "dir/" -> "dir", as OutputDir
  partial_ = out_;
  partial_ += ".partial";
  // Rank 0's verdict, shared by every rank: "" (go on), "C" + a configuration error (the
  // directory cannot be used: exit 2) or "W" + a write error (exit 1).
  std::string error = is_root() ? open_partial(fingerprint) : std::string();
  error = agree_on_error(error);
  if (error.empty()) return;
  if (error[0] == 'C') throw ConfigError(error.substr(1));
  throw std::runtime_error(error.substr(1));
}

std::string Evaluator::open_partial(const std::string& fingerprint) const {
  const fs::path fp = partial_ / "fingerprint";
  std::error_code ec;
  if (fs::exists(fp, ec)) {
    if (read_text(fp) == fingerprint) return {};
    return "C--out: '" + partial_.string() + "' holds an interrupted " + study_ +
           " run with a different configuration; rerun with the same options to resume it, "
           "or remove it to start afresh";
  }
  const bool created = fs::create_directories(partial_, ec);
  if (ec) return "C--out: cannot create '" + partial_.string() + "': " + ec.message();
  try {
    write_file_atomic(fp, fingerprint);
  } catch (const std::exception& e) {
    if (created) fs::remove_all(partial_, ec);  // nothing to resume from
    return std::string("W") + e.what();
  }
  return {};
}

std::vector<std::string> Evaluator::run(const std::string& tag, std::size_t n,
                                        const std::function<std::string(std::size_t)>& row) {
  std::vector<std::string> rows(n);
  std::vector<char> have(n, 0);
  barrier();  // the partial directory exists
  {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(partial_, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(tag + "-r", 0) == 0 && e.path().extension() == ".log")
        read_log_text(read_text(e.path()), rows, have);
    }
  }
  barrier();  // everyone has read the logs before anyone appends
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < n; ++i)
    if (!have[i]) todo.push_back(i);
  resumed_ += n - todo.size();
  // This rank's share: every size-th missing item.
  std::vector<std::size_t> mine;
  for (std::size_t k = static_cast<std::size_t>(g_rank); k < todo.size(); k += static_cast<std::size_t>(g_size))
    mine.push_back(todo[k]);

  const fs::path log_path = partial_ / (tag + "-r" + std::to_string(g_rank) + ".log");
  drop_truncated_line(log_path);
  std::FILE* log = std::fopen(log_path.c_str(), "ab");
  if (!log) abort_all("cannot append to '" + log_path.string() + "': " + std::strerror(errno));

  std::mutex mu;
  std::atomic<std::size_t> done{0};
  std::string my_text;
  const auto t_start = std::chrono::steady_clock::now();
  auto last_print = t_start;
  const std::exception_ptr error = run_parallel(mine.size(), jobs_, [&](std::size_t k) {
    const std::size_t i = mine[k];
    std::string r = row(i);
    std::lock_guard<std::mutex> lock(mu);
    const std::string line = std::to_string(i) + "\t" + r + "\n";
    if (std::fputs(line.c_str(), log) < 0 || std::fflush(log) != 0)
      throw std::runtime_error("cannot write '" + log_path.string() + "': " + std::strerror(errno));
    my_text += line;
    rows[i] = std::move(r);
    have[i] = 1;
    const std::size_t d = ++done;
    if (progress_) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_print > std::chrono::milliseconds(100) || d == mine.size()) {
        last_print = now;
        std::fprintf(stderr, "\r%s %s: %zu/%zu", study_.c_str(), tag.c_str(), d + (n - todo.size()), n);
        std::fflush(stderr);
      }
    }
  });
  std::fclose(log);
  if (progress_ && !mine.empty()) std::fprintf(stderr, "\n");
  evaluated_ += done.load();
  if (error) rethrow_everywhere(error);
  // Gather the other ranks' new rows.
  if (g_size > 1) read_log_text(all_gather(my_text), rows, have);
  return rows;
}

void Evaluator::finish() {
  barrier();
  if (!is_root()) return;
  std::error_code ec;
  fs::remove_all(partial_, ec);
}

}  // namespace varp::study
