#include "common/ipopt_lock.h"

namespace chicane::common {

std::mutex& IpoptMutex() {
  static std::mutex m;
  return m;
}

}  // namespace chicane::common
