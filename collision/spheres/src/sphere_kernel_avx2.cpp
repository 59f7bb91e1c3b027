// The AVX2+FMA build of the batched kernel (compiled with -mavx2 -mfma when RECEDE_SPHERES_AVX2;
// plain arrays only cross this boundary). Used only after a runtime CPU check.
#include "sphere_kernel_impl.hpp"

namespace recede::collision::kernel {

#if defined(RECEDE_SPHERES_AVX2)
void check_batch_avx2(const ModelData<float>& m, const double* const* qs, int count,
                      bool* out) noexcept {
  run_batch(m, qs, count, out);
}
unsigned check_block_any_avx2(const ModelData<float>& m, const double* const* qs,
                              unsigned* sure_bits) noexcept {
  return run_block_any(m, qs, sure_bits);
}
bool avx2_available() noexcept {
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#else
void check_batch_avx2(const ModelData<float>& m, const double* const* qs, int count,
                      bool* out) noexcept {
  check_batch_generic(m, qs, count, out);
}
unsigned check_block_any_avx2(const ModelData<float>& m, const double* const* qs,
                              unsigned* sure_bits) noexcept {
  return check_block_any_generic(m, qs, sure_bits);
}
bool avx2_available() noexcept { return false; }
#endif

}  // namespace recede::collision::kernel
