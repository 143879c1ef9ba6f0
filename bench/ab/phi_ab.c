// phi_ab.c: two builds of one scene's scalar phi_f64, timed in one process
// (tools/packet_ab.sh --scalar), for comparing code generators on a noisy
// machine: the objects of both (`csgc compile --prefix a` and `b`) run
// interleaved on the same rays, best of 7 each, over random rays from a
// sphere of twice the extent towards the middle and over a camera's 512 x 512
// rays from twice the extent away on a diagonal (argv[1] the tangent of the
// half field of view, default 0.5), as bench/ab/packet_ab.c forms them; and
// counts the rays whose t differs between the two.
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
double a_phi_f64(const double o[3], const double d[3], double tmin);
double b_phi_f64(const double o[3], const double d[3], double tmin);
extern double EXTENT; // the scene's extent (from its header)
#define SIDE 512
#define N (SIDE * SIDE)
static double cam[N][6], rnd[N][6];
static double now() { struct timespec a; clock_gettime(CLOCK_MONOTONIC, &a); return a.tv_sec + 1e-9 * a.tv_nsec; }
typedef double (*Phi)(const double *, const double *, double);
static double run(Phi f, double (*rays)[6]) {
  double s = 0, t0 = now();
  for (int i = 0; i < N; ++i) { double t = f(rays[i], rays[i] + 3, 0); if (t < INFINITY) s += t; }
  double dt = now() - t0;
  if (s == 42.42) puts("!");
  return N / dt / 1e6;
}
static int differ(double (*rays)[6]) {
  int n = 0;
  for (int i = 0; i < N; ++i) {
    double x = a_phi_f64(rays[i], rays[i] + 3, 0), y = b_phi_f64(rays[i], rays[i] + 3, 0);
    n += !(x == y) && !(x != x && y != y);
  }
  return n;
}
int main(int argc, char **argv) {
  const double fov = argc > 1 ? atof(argv[1]) : 0.5;
  double r = 2 * (EXTENT > 1 ? EXTENT : 1);
  double eye[3] = {0.6 * r, -0.7 * r, 0.4 * r}, w[3], len = sqrt(eye[0]*eye[0]+eye[1]*eye[1]+eye[2]*eye[2]);
  for (int k = 0; k < 3; ++k) w[k] = -eye[k] / len;
  double u[3] = {-w[1], w[0], 0}, ul = sqrt(u[0]*u[0]+u[1]*u[1]); for (int k = 0; k < 3; ++k) u[k] /= ul;
  double v[3] = {w[1]*u[2]-w[2]*u[1], w[2]*u[0]-w[0]*u[2], w[0]*u[1]-w[1]*u[0]};
  srand(3);
  for (int i = 0; i < N; ++i) {
    double x = ((i % SIDE + 0.5) / SIDE * 2 - 1) * fov, y = ((i / SIDE + 0.5) / SIDE * 2 - 1) * fov, d[3], dl = 0;
    for (int k = 0; k < 3; ++k) { d[k] = w[k] + x * u[k] + y * v[k]; dl += d[k]*d[k]; }
    for (int k = 0; k < 3; ++k) { cam[i][k] = eye[k]; cam[i][3 + k] = d[k] / sqrt(dl); }
    double o[3], ol = 0; for (int k = 0; k < 3; ++k) { o[k] = rand() / (double)RAND_MAX - .5; ol += o[k]*o[k]; }
    double e[3], el = 0; for (int k = 0; k < 3; ++k) { o[k] *= r / sqrt(ol); e[k] = -o[k] / r + 0.2 * (rand() / (double)RAND_MAX - .5) * 3.4; el += e[k]*e[k]; }
    for (int k = 0; k < 3; ++k) { rnd[i][k] = o[k]; rnd[i][3 + k] = e[k] / sqrt(el); }
  }
  double best[4] = {0};
  for (int rep = 0; rep < 7; ++rep) {
    double x[4] = {run(a_phi_f64, rnd), run(b_phi_f64, rnd), run(a_phi_f64, cam), run(b_phi_f64, cam)};
    for (int k = 0; k < 4; ++k) if (x[k] > best[k]) best[k] = x[k];
  }
  printf("random phi A %.1f B %.1f (%.2f) | camera phi A %.1f B %.1f (%.2f) | t differing: random %d, camera %d\n",
         best[0], best[1], best[1] / best[0], best[2], best[3], best[3] / best[2], differ(rnd), differ(cam));
}
