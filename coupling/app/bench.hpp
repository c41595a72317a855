#pragma once
// `swirl bench`: timings of the solver's parts, printed (or as JSON). Benchmarks, not tests.
#include <cstddef>
#include <string>

namespace swirl::app {
/// max_particles: the largest fast-summation case (1e4 ... 1e6); end_to_end: run wing_ar8.
int run_bench(bool json, const std::string& seed_case, std::size_t max_particles, bool end_to_end);
}
