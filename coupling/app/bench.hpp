#pragma once
// `swirl bench`: timings of the solver's parts, printed (or as JSON). Benchmarks, not tests.
#include <string>

namespace swirl::app {
int run_bench(bool json, const std::string& seed_case);
}
