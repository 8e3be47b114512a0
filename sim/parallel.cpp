#include "stepmap/sim/parallel.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <thread>
#include <vector>

namespace stepmap::sim {

unsigned simulation_threads() {
  if (const char* env = std::getenv("STEPMAP_SIM_THREADS")) {
    const int n = std::atoi(env);
    if (n > 0) return static_cast<unsigned>(std::min(n, 64));
  }
  return std::clamp(std::thread::hardware_concurrency(), 1u, 64u);
}

void parallel_for(std::size_t count, std::size_t chunk,
                  const std::function<void(std::size_t, std::size_t)>& body) {
  const unsigned threads = simulation_threads();
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t begin = next.fetch_add(chunk); begin < count; begin = next.fetch_add(chunk)) {
      body(begin, std::min(count, begin + chunk));
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

}  // namespace stepmap::sim
