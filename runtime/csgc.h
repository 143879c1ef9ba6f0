/* csgc.h: the C ABI through which every backend hands out a scene's
 * ray-distance function.
 *
 * A backend (the reference interpreter, the LLVM JIT) fills a csgc_scene: a
 * table of function pointers plus the facts a caller needs to size buffers.
 * The renderer, the REPL and the benchmarks see only this table, so they know
 * nothing of LLVM. Object files written by `csgc compile` export the same
 * entry points under a prefix, without the `self` argument.
 *
 * Conventions shared by every entry point:
 * - a ray is o + t*d; d need not be unit length, t is in units of |d| (the
 *   tools pass unit directions, so t is a distance in scene units);
 * - crossings are the ends of the regularized intervals in which the ray
 *   meets the solid (LANGUAGE.md, "Meaning of the ray-distance function");
 *   a crossing counts when t >= tmin, and one that lies within the scene's
 *   regularization tolerance below tmin is reported as tmin;
 * - phi returns +inf when there is no crossing; it never returns NaN for
 *   finite o and nonzero finite d;
 * - normals are outward unit normals of the solid at the crossing;
 * - leaf ids index the scene's leaves (one per source solid, in source order);
 *   -1 when there is no hit.
 * - packet forms take W rays in SoA layout: rays[0*W..] = ox, rays[1*W..] = oy,
 *   rays[2*W..] = oz, rays[3*W..] = dx, rays[4*W..] = dy, rays[5*W..] = dz,
 *   where W is the packet width stated in the table for that precision.
 */
#ifndef CSGC_RUNTIME_CSGC_H
#define CSGC_RUNTIME_CSGC_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct csgc_hit_f64 {
  double t;
  double normal[3];
  int32_t leaf;
} csgc_hit_f64;

typedef struct csgc_hit_f32 {
  float t;
  float normal[3];
  int32_t leaf;
} csgc_hit_f32;

/* One end of a span along the ray: entering = 1 where the ray goes into the
 * solid with increasing t, 0 where it leaves. */
typedef struct csgc_crossing_f64 {
  double t;
  double normal[3];
  int32_t leaf;
  int32_t entering;
} csgc_crossing_f64;

typedef struct csgc_crossing_f32 {
  float t;
  float normal[3];
  int32_t leaf;
  int32_t entering;
} csgc_crossing_f32;

typedef double (*csgc_phi_f64_fn)(const void *self, const double o[3],
                                  const double d[3], double tmin);
typedef float (*csgc_phi_f32_fn)(const void *self, const float o[3],
                                 const float d[3], float tmin);
/* Returns 1 on a hit (out filled), 0 on a miss (out->t = inf, leaf = -1). */
typedef int32_t (*csgc_hit_f64_fn)(const void *self, const double o[3],
                                   const double d[3], double tmin,
                                   csgc_hit_f64 *out);
typedef int32_t (*csgc_hit_f32_fn)(const void *self, const float o[3],
                                   const float d[3], float tmin,
                                   csgc_hit_f32 *out);
/* Writes at most `capacity` crossings with t >= tmin in ascending order and
 * returns how many there are; capacity >= max_crossings always suffices.
 * Generated code for a scene that is one large union finds them in buffers
 * that start small and move to the heap for a ray that meets many of its
 * children: -1 (nothing written) only when that memory cannot be had. */
typedef int32_t (*csgc_crossings_f64_fn)(const void *self, const double o[3],
                                         const double d[3], double tmin,
                                         csgc_crossing_f64 *out,
                                         int32_t capacity);
typedef int32_t (*csgc_crossings_f32_fn)(const void *self, const float o[3],
                                         const float d[3], float tmin,
                                         csgc_crossing_f32 *out,
                                         int32_t capacity);
/* Packet forms over W rays (SoA, see above): t_out[W]. */
typedef void (*csgc_phi_packet_f64_fn)(const void *self, const double *rays,
                                       double tmin, double *t_out);
typedef void (*csgc_phi_packet_f32_fn)(const void *self, const float *rays,
                                       float tmin, float *t_out);
/* hit packet: out[0*W..] = t, out[1..3 *W..] = normal xyz; leaf_out[W]. */
typedef void (*csgc_hit_packet_f64_fn)(const void *self, const double *rays,
                                       double tmin, double *out,
                                       int32_t *leaf_out);
typedef void (*csgc_hit_packet_f32_fn)(const void *self, const float *rays,
                                       float tmin, float *out,
                                       int32_t *leaf_out);

typedef struct csgc_scene {
  const void *self;      /* passed back as the first argument */
  int32_t leaf_count;    /* leaves, ids 0 .. leaf_count-1 */
  int32_t max_crossings; /* upper bound on crossings of any ray */
  int32_t packet_width_f64;
  int32_t packet_width_f32;
  double bounds_lo[3]; /* conservative box of the solid; +-inf where unbounded */
  double bounds_hi[3];
  double extent; /* the scene's size, used for tolerances and error figures */

  csgc_phi_f64_fn phi_f64;
  csgc_hit_f64_fn hit_f64;
  csgc_crossings_f64_fn crossings_f64;
  csgc_phi_packet_f64_fn phi_packet_f64;
  csgc_hit_packet_f64_fn hit_packet_f64;

  csgc_phi_f32_fn phi_f32;
  csgc_hit_f32_fn hit_f32;
  csgc_crossings_f32_fn crossings_f32;
  csgc_phi_packet_f32_fn phi_packet_f32;
  csgc_hit_packet_f32_fn hit_packet_f32;
} csgc_scene;

#ifdef __cplusplus
}
#endif

#endif
