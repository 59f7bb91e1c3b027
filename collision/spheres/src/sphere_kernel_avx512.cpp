// The AVX-512 build of the batched kernel: the same body with 16 lanes per block (compiled with
// -mavx512f -mavx512dq -mavx512vl -mfma when RECEDE_SPHERES_AVX512). Used only after a runtime
// CPU check; plain arrays only cross this boundary.
#if defined(RECEDE_SPHERES_AVX512)
#define RECEDE_KERNEL_LANES 16
#endif
#include "sphere_kernel_impl.hpp"

namespace recede::collision::kernel {

#if defined(RECEDE_SPHERES_AVX512)
void check_batch_avx512(const ModelData<float>& m, const double* const* qs, int count,
                        bool* out) noexcept {
  run_batch(m, qs, count, out);
}
unsigned check_block_any_avx512(const ModelData<float>& m, const double* const* qs,
                                unsigned* sure_bits) noexcept {
  return run_block_any(m, qs, sure_bits);
}
bool avx512_available() noexcept {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("fma");
}
#else
void check_batch_avx512(const ModelData<float>& m, const double* const* qs, int count,
                        bool* out) noexcept {
  check_batch_generic(m, qs, count, out);
}
unsigned check_block_any_avx512(const ModelData<float>& m, const double* const* qs,
                                unsigned* sure_bits) noexcept {
  // Not compiled in: avx512_available() is false, so this is never called with 16 lanes.
  return check_block_any_generic(m, qs, sure_bits);
}
bool avx512_available() noexcept { return false; }
#endif

}  // namespace recede::collision::kernel
