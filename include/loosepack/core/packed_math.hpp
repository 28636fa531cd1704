#pragma once
// Square roots over arrays, two lanes at a time where SSE2 is there. The packed
// instructions round exactly as the scalar ones, so results are bit for bit those of
// std::sqrt; they halve the count of the slowest instructions of the frictional pair loop
// and skip std::sqrt's errno check.
#include <cmath>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace loosepack {

// out[k] = sqrt(num[k] / den[k]) for k < count.
inline void sqrt_of_quotients(const double* num, const double* den, double* out, int count) {
  int k = 0;
#ifdef __SSE2__
  for (; k + 1 < count; k += 2)
    _mm_storeu_pd(out + k, _mm_sqrt_pd(_mm_div_pd(_mm_loadu_pd(num + k), _mm_loadu_pd(den + k))));
#endif
  for (; k < count; ++k) out[k] = std::sqrt(num[k] / den[k]);
}

// out[k] = sqrt(in[k]) for k < count.
inline void square_roots(const double* in, double* out, int count) {
  int k = 0;
#ifdef __SSE2__
  for (; k + 1 < count; k += 2) _mm_storeu_pd(out + k, _mm_sqrt_pd(_mm_loadu_pd(in + k)));
#endif
  for (; k < count; ++k) out[k] = std::sqrt(in[k]);
}

}  // namespace loosepack
