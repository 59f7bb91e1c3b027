// The portable build of the kernel (baseline ISA; SSE2 on x86-64) and the double-precision path.
#include "sphere_kernel_impl.hpp"

namespace recede::collision::kernel {

bool check_one(const ModelData<double>& m, const double* q) noexcept {
  const double* lanes[1] = {q};
  return run_block<double>(m, lanes);
}

void check_batch_generic(const ModelData<float>& m, const double* const* qs, int count,
                         bool* out) noexcept {
  run_batch(m, qs, count, out);
}

unsigned check_block_any_generic(const ModelData<float>& m, const double* const* qs,
                                 unsigned* sure_bits) noexcept {
  return run_block_any(m, qs, sure_bits);
}

}  // namespace recede::collision::kernel
