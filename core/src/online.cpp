// The online loop's entry point; its units are in online/ (loop.cpp: the loop and its modes).
#include "online.hpp"

#include <stdexcept>

#include "online/loop.hpp"

namespace recede::online {

LoopResult run(const LoopInput& in, Trajectory& trajectory) {
  if (!in.shadow || !in.timed || !in.static_checker || !in.exact_checker)
    throw std::invalid_argument(
        "online::run needs a shadow controller, a timed and a static checker");
  return Loop(in, trajectory).run();
}

}  // namespace recede::online
