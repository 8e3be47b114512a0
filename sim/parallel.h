#pragma once
// How sim/ spreads work over cores: chunks of rows claimed from an atomic counter. Every renderer
// writes only its own rows and draws its noise from (seed, frame, row or pixel), so the results
// never depend on the thread count.
#include <cstddef>
#include <functional>

namespace stepmap::sim {

// Threads the renderers use: STEPMAP_SIM_THREADS if set, else every core.
unsigned simulation_threads();

// Runs body(begin, end) over [0, count) in chunks on simulation_threads() threads.
void parallel_for(std::size_t count, std::size_t chunk,
                  const std::function<void(std::size_t, std::size_t)>& body);

}  // namespace stepmap::sim
