// SO(3) primitives of lib/include/varp/so3.hpp. Each iteration takes its input from a pool of 1024
// precomputed, seeded inputs (so neither branch prediction on one value nor constant folding
// flatters the result) and feeds the result to benchmark::DoNotOptimize.
//   BM_Exp          Exp(w), |w| uniform in [0, pi), uniform random axis
//   BM_Log/random   Log(R), R = Exp(w) with w as for BM_Exp (angles above 2.5 rad, ~20% of them,
//                   take the symmetric-part branch)
//   BM_Log/small    Log(R) with |w| uniform in [0, 0.5): the closed loop's regime (bench_step)
//   BM_Log/near_pi  Log(R) with |w| = pi - delta, delta log-uniform in [1e-12, 1e-2]
//   BM_DexpInv      dexp_inv(w, v), |w| uniform in [0, pi), v uniform in [-1, 1]^3
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "varp/model/random.hpp"
#include "varp/lie/so3.hpp"

namespace {

using varp::Mat3;
using varp::Vec3;
namespace so3 = varp::so3;

constexpr std::size_t kRotationPool = 1024;  // power of two: index with a mask

std::vector<Vec3> rotvecs(std::uint64_t seed, double lo, double hi) {
  varp::Rng rng(seed);
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < kRotationPool; ++i) out.push_back(rng.uniform(lo, hi) * rng.unit_vector());
  return out;
}

std::vector<Mat3> rotations(const std::vector<Vec3>& ws) {
  std::vector<Mat3> out;
  for (const Vec3& w : ws) out.push_back(so3::Exp(w));
  return out;
}

void BM_Exp(benchmark::State& state) {
  const std::vector<Vec3> pool = rotvecs(1, 0.0, so3::kPi);
  std::size_t i = 0;
  for (auto _ : state) {
    Mat3 R = so3::Exp(pool[i++ & (kRotationPool - 1)]);
    benchmark::DoNotOptimize(R);
  }
}
BENCHMARK(BM_Exp);

void run_log(benchmark::State& state, const std::vector<Mat3>& pool) {
  std::size_t i = 0;
  for (auto _ : state) {
    Vec3 L = so3::Log(pool[i++ & (kRotationPool - 1)]);
    benchmark::DoNotOptimize(L);
  }
}

void BM_Log_random(benchmark::State& state) { run_log(state, rotations(rotvecs(2, 0.0, so3::kPi))); }
BENCHMARK(BM_Log_random)->Name("BM_Log/random");

void BM_Log_small(benchmark::State& state) { run_log(state, rotations(rotvecs(3, 0.0, 0.5))); }
BENCHMARK(BM_Log_small)->Name("BM_Log/small");

void BM_Log_near_pi(benchmark::State& state) {
  varp::Rng rng(4);
  std::vector<Vec3> ws;
  for (std::size_t k = 0; k < kRotationPool; ++k)
    ws.push_back((so3::kPi - std::pow(10.0, rng.uniform(-12.0, -2.0))) * rng.unit_vector());
  run_log(state, rotations(ws));
}
BENCHMARK(BM_Log_near_pi)->Name("BM_Log/near_pi");

void BM_DexpInv(benchmark::State& state) {
  const std::vector<Vec3> ws = rotvecs(5, 0.0, so3::kPi);
  varp::Rng rng(6);
  std::vector<Vec3> vs;
  for (std::size_t k = 0; k < kRotationPool; ++k)
    vs.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kRotationPool - 1);
    Vec3 r = so3::dexp_inv(ws[k], vs[k]);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_DexpInv);

}  // namespace
