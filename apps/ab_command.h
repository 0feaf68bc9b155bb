#pragma once
// `chicane ab`: two controllers on identical conditions, each seed of each side a separate
// `chicane sim` process (experiments/ab/ab_runner.h); writes DIR/ab.json and prints the table.

#include <iosfwd>

#include "experiments/ab/ab_runner.h"

namespace chicane::apps {

/// Runs the comparison, writes OUT/ab.json, prints the table to `out` and the progress bar to
/// `progress`. Returns 0 when every run completed, 2 when some failed (listed in ab.json and the
/// table). Throws std::runtime_error for bad options.
int RunAbCommand(const experiments::AbOptions& options, std::ostream& out, std::ostream& progress);

}  // namespace chicane::apps
