// packet_ab.c: two builds of one scene's packet entry points, timed in one
// process (tools/packet_ab.sh). On a shared machine whose rates move by a
// third from minute to minute, two binaries compared in separate runs say
// little; here the objects of both (`csgc compile --prefix a` and `b`) run
// interleaved on the same rays, best of 7 each: phi_packet_f32 and
// hit_packet_f32 (-DF64: _f64) over a camera's rays (512 x 512 from twice the extent away
// on a diagonal, W neighbouring pixels of a row per packet; argv[1] the
// tangent of the half field of view, default 0.5; argv[2] "scale": the
// scale benchmark's camera instead, from (0, 0, 5) along -z) and over random
// rays from a sphere of twice the extent towards the middle. W: the objects' packet
// width (-DW=, from the header; the objects are compiled for this host).
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <stdint.h>
// -DF64: the f64 entry points instead (W then the f64 packet width).
#ifdef F64
typedef double real;
#define a_phi_packet a_phi_packet_f64
#define b_phi_packet b_phi_packet_f64
#define a_hit_packet a_hit_packet_f64
#define b_hit_packet b_hit_packet_f64
#else
typedef float real;
#define a_phi_packet a_phi_packet_f32
#define b_phi_packet b_phi_packet_f32
#define a_hit_packet a_hit_packet_f32
#define b_hit_packet b_hit_packet_f32
#endif
void a_phi_packet(const real *rays, real tmin, real *t_out);
void b_phi_packet(const real *rays, real tmin, real *t_out);
void a_hit_packet(const real *rays, real tmin, real *out, int32_t *leaf);
void b_hit_packet(const real *rays, real tmin, real *out, int32_t *leaf);
extern double EXTENT; // the scene's extent (from its header)
#ifndef W
#define W 16
#endif
#define SIDE 512
#define N (SIDE*SIDE)
static real cam[N/W][6*W], rnd[N/W][6*W];
static double now() { struct timespec a; clock_gettime(CLOCK_MONOTONIC, &a); return a.tv_sec + 1e-9 * a.tv_nsec; }
typedef void (*Phi)(const real *, real, real *);
typedef void (*Hit)(const real *, real, real *, int32_t *);
static double runPhi(Phi f, real (*rays)[6*W]) { real out[W]; double s = 0, t0 = now();
  for (int p = 0; p < N/W; ++p) { f(rays[p], 0, out); s += out[W/2]; } double dt = now() - t0; if (s == 42.42) puts("!"); return N / dt / 1e6; }
static double runHit(Hit f, real (*rays)[6*W]) { real out[4*W]; int32_t leaf[W]; double s = 0, t0 = now();
  for (int p = 0; p < N/W; ++p) { f(rays[p], 0, out, leaf); s += out[W/2]; } double dt = now() - t0; if (s == 42.42) puts("!"); return N / dt / 1e6; }
int main(int argc, char **argv) {
  double r = 2 * (EXTENT > 1 ? EXTENT : 1);
  double eye[3] = {0.6 * r, -0.7 * r, 0.4 * r}, w[3], len = sqrt(eye[0]*eye[0]+eye[1]*eye[1]+eye[2]*eye[2]);
  for (int k = 0; k < 3; ++k) w[k] = -eye[k] / len;
  double u[3] = {-w[1], w[0], 0}, ul = sqrt(u[0]*u[0]+u[1]*u[1]); for (int k = 0; k < 3; ++k) u[k] /= ul;
  double v[3] = {w[1]*u[2]-w[2]*u[1], w[2]*u[0]-w[0]*u[2], w[0]*u[1]-w[1]*u[0]};
  double fov = argc > 1 ? atof(argv[1]) : 0.5;
  if (argc > 2 && !strcmp(argv[2], "scale")) { // the scale benchmark's camera: from (0, 0, 5) along -z
    const double e[3] = {0, 0, 5}, f[3] = {0, 0, -1}, x[3] = {1, 0, 0}, y[3] = {0, 1, 0};
    for (int k = 0; k < 3; ++k) eye[k] = e[k], w[k] = f[k], u[k] = x[k], v[k] = y[k];
  }
  srand(3);
  for (int i = 0; i < N; ++i) {
    double x = ((i % SIDE + 0.5) / SIDE * 2 - 1) * fov, y = ((i / SIDE + 0.5) / SIDE * 2 - 1) * fov, d[3], dl = 0;
    for (int k = 0; k < 3; ++k) { d[k] = w[k] + x * u[k] + y * v[k]; dl += d[k]*d[k]; }
    for (int k = 0; k < 3; ++k) { cam[i/W][k*W + i%W] = eye[k]; cam[i/W][(3+k)*W + i%W] = d[k] / sqrt(dl); }
    double o[3], ol = 0; for (int k = 0; k < 3; ++k) { o[k] = rand() / (double)RAND_MAX - .5; ol += o[k]*o[k]; }
    double e[3], el = 0; for (int k = 0; k < 3; ++k) { o[k] *= r / sqrt(ol); e[k] = -o[k] / r + 0.2 * (rand() / (double)RAND_MAX - .5) * 3.4; el += e[k]*e[k]; }
    for (int k = 0; k < 3; ++k) { rnd[i/W][k*W + i%W] = o[k]; rnd[i/W][(3+k)*W + i%W] = e[k] / sqrt(el); }
  }
  double best[8] = {0};
  for (int rep = 0; rep < 7; ++rep) {
    double x[8] = {runPhi(a_phi_packet, cam), runPhi(b_phi_packet, cam), runHit(a_hit_packet, cam), runHit(b_hit_packet, cam),
                   runPhi(a_phi_packet, rnd), runPhi(b_phi_packet, rnd), runHit(a_hit_packet, rnd), runHit(b_hit_packet, rnd)};
    for (int k = 0; k < 8; ++k) if (x[k] > best[k]) best[k] = x[k];
  }
  printf("camera phi A %.1f B %.1f (%.2f)  hit A %.1f B %.1f (%.2f) | random phi A %.1f B %.1f (%.2f) hit A %.1f B %.1f (%.2f)\n",
         best[0], best[1], best[1]/best[0], best[2], best[3], best[3]/best[2], best[4], best[5], best[5]/best[4], best[6], best[7], best[7]/best[6]);
}
