#include "live/generation_threads.h"

#include "models/network.h"

namespace choreo {

void set_generation_threads(int threads) { set_compute_threads(threads); }

}  // namespace choreo
