#pragma once
// The process-wide lock every Ipopt solve holds (planning's minimum-curvature QPs, the MPC's NLPs).
// Ipopt's linear solver MUMPS is not thread-safe: two OptimizeTNLP calls at once, on any two
// IpoptApplication objects, abort the process. This header needs no Ipopt: it is a std::mutex.

#include <mutex>

namespace chicane::common {

/// The one lock every Ipopt solve in this process holds around OptimizeTNLP.
std::mutex& IpoptMutex();

}  // namespace chicane::common
