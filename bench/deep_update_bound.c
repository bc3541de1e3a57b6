/* The fastest the deep Q(lambda) / QET(lambda) update can run on this machine
 * (bench/bench_deep_bound.py compiles and runs it).
 *
 * Only the part of a step that must touch every weight: the dense layer's
 * accumulating trace, ADAM's two moments and the weights (131,072 of the MinAtar
 * network's 132k parameters) and, for QET(lambda), Theta (|A| d x |A| d, Breakout:
 * 3 x 129 x 3 x 129) with its ADAM moments.  Each element is read and written once
 * per step in one vectorised loop (the ideal fusion), IEEE float32 with denormals
 * flushed as XLA's CPU runtime does, the seeds split over OpenMP threads.  No
 * forward pass, no game: a real step costs more.  The gradient is the rank-one
 * outer product f h^T of the dense layer; the numbers are arbitrary but finite.
 *
 *     deep_update_bound SEEDS STEPS QET   (QET = 0 or 1; threads from OMP_NUM_THREADS)
 */
#include <math.h>
#include <omp.h>
#include <pmmintrin.h>
#include <stdio.h>
#include <stdlib.h>
#include <xmmintrin.h>

#define ROWS 1024 /* flat(conv(S)): 8 x 8 x 16 */
#define COLS 128  /* hidden units */
#define HEAD 129  /* d = hidden + 1 */
#define ACTIONS 3 /* Breakout */

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s SEEDS STEPS QET\n", argv[0]);
    return 2;
  }
  const long seeds = atol(argv[1]), steps = atol(argv[2]), qet = atol(argv[3]);
  const long n = (long)ROWS * COLS, nt = qet ? (long)ACTIONS * HEAD * ACTIONS * HEAD : 0;
  const long row = (long)ACTIONS * HEAD;
  float *w = aligned_alloc(64, 4 * 4 * seeds * n), *e = w + seeds * n, *mu = e + seeds * n, *nu = mu + seeds * n;
  float *th = nt ? aligned_alloc(64, 4 * 3 * seeds * nt) : NULL, *tmu = th + seeds * nt, *tnu = tmu + seeds * nt;
  static float f[ROWS], h[COLS], x[ACTIONS * HEAD];
  for (long i = 0; i < 4 * seeds * n; i++) w[i] = 1e-3f * (i % 97);
  for (long i = 0; i < 3 * seeds * nt; i++) th[i] = 1e-3f * (i % 89);
  for (int i = 0; i < ROWS; i++) f[i] = 0.1f * (i % 3);
  for (int j = 0; j < COLS; j++) h[j] = 0.01f * (j % 5);
  for (int j = 0; j < ACTIONS * HEAD; j++) x[j] = 0.01f * (j % 7);
  const float b1 = 0.9f, b2 = 0.999f, eps = 1e-4f, lr = 1e-4f, beta = 0.1f, decay = 0.95f * 0.995f;
#pragma omp parallel
  {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  const double t0 = omp_get_wtime();
  for (long t = 1; t <= steps; t++) {
    /* ADAM's bias corrections as multipliers (XLA rewrites the divisions by scalars so) */
    const float ic1 = 1 / (1 - powf(b1, t)), isc2 = 1 / sqrtf(1 - powf(b2, t));
    const float delta = 0.01f * (t % 7), correction = 1e-3f;
#pragma omp parallel for schedule(static) collapse(2)
    for (long s = 0; s < seeds; s++)
      for (int i = 0; i < ROWS; i++) {
        const long o = s * n + (long)i * COLS;
        const float fi = f[i];
#pragma omp simd
        for (int j = 0; j < COLS; j++) {
          const float g = fi * h[j], tr = decay * e[o + j] + g, u = delta * tr + correction * g;
          const float m = b1 * mu[o + j] + (1 - b1) * u, v = b2 * nu[o + j] + (1 - b2) * u * u;
          e[o + j] = tr;
          mu[o + j] = m;
          nu[o + j] = v;
          w[o + j] += lr * (m * ic1) / (sqrtf(v) * isc2 + eps);
        }
      }
    if (nt) {
#pragma omp parallel for schedule(static) collapse(2)
      for (long s = 0; s < seeds; s++)
        for (long r = 0; r < row; r++) {
          const long o = s * nt + r * row;
          const float xr = (r / HEAD == t % ACTIONS) ? x[r] : 0.0f; /* the step reaches Theta_A only */
#pragma omp simd
          for (long k = 0; k < row; k++) {
            const float u = xr * (x[k] - th[o + k]);
            const float m = b1 * tmu[o + k] + (1 - b1) * u, v = b2 * tnu[o + k] + (1 - b2) * u * u;
            tmu[o + k] = m;
            tnu[o + k] = v;
            th[o + k] += beta * (m * ic1) / (sqrtf(v) * isc2 + eps);
          }
        }
    }
  }
  const double seconds = omp_get_wtime() - t0, bytes = 2.0 * 4 * (4 * n + 3 * nt);
  printf("{\"seed_steps_per_s\": %.1f, \"bytes_per_seed_step\": %.0f, \"threads\": %d, \"checksum\": %g}\n",
         seeds * steps / seconds, bytes, omp_get_max_threads(), (double)w[12345] + (nt ? th[777] : 0));
  return 0;
}
