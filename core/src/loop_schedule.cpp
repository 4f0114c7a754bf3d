#include "fsi/core/loop_schedule.hpp"

#include <cstdlib>
#include <omp.h>

namespace fsi::core {

bool use_default_loop_schedule() {
    if (std::getenv("OMP_SCHEDULE") != nullptr) {
        return false;
    }
    omp_set_schedule(omp_sched_static, 0); // 0: one block per thread
    return true;
}

} // namespace fsi::core
