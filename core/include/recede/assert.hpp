#pragma once
// RECEDE_DEMAND(cond, msg): always checked; throws std::logic_error naming file:line (misuse).
// RECEDE_ASSERT(cond): debug builds only, for hot paths; aborts.
#include <cassert>
#include <stdexcept>
#include <string>

#define RECEDE_DEMAND(cond, msg)                                                       \
  do {                                                                                 \
    if (!(cond)) {                                                                     \
      throw std::logic_error(std::string(__FILE__) + ":" + std::to_string(__LINE__) +  \
                             ": requirement '" #cond "' failed: " + std::string(msg)); \
    }                                                                                  \
  } while (false)

#define RECEDE_ASSERT(cond) assert(cond)
