/*
 * The small plant the C host test and its Rust twin (examples/c_twin.rs) both fly: vertical
 * dynamics z'' = u/m - g (no ground effect) over a deck heaving 0.1 m at 0.3 Hz, a range
 * sensor (every step, ±1 cm uniform noise) and an accelerometer (±0.05 m/s²). Only +, -, *
 * and / on float, so that C and Rust compute the same bits (no libm, no contraction:
 * build with -ffp-contract=off); the deck turns by a fixed rotation per step and the noise
 * is a 32-bit LCG.
 */
#ifndef QUADLAND_TEST_PLANT_H
#define QUADLAND_TEST_PLANT_H

#include <stdint.h>

#define PLANT_DT 0.01f
#define PLANT_MASS 0.5f
#define PLANT_G 9.81f
#define PLANT_DECK_A 0.1f
#define PLANT_DECK_W 1.8849556f   /* 2π·0.3 rad/s */
#define PLANT_ROT_C 0.99982235f   /* cos(ω·dt) */
#define PLANT_ROT_S 0.018848440f  /* sin(ω·dt) */
#define PLANT_RANGE_NOISE 0.02f   /* full width of the uniform range noise, m */
#define PLANT_ACCEL_NOISE 0.1f    /* full width of the uniform accelerometer noise, m/s² */
#define PLANT_Z0 3.0f
#define PLANT_REQUEST_STEP 500u
#define PLANT_MAX_STEPS 6000u

typedef struct {
  float z, v, a;   /* vehicle height, velocity, acceleration */
  float s, c;      /* deck phasor: z_d = A·s, ż_d = A·ω·c */
  uint32_t rng;
} Plant;

static inline void plant_init(Plant *p) {
  p->z = PLANT_Z0; p->v = 0.0f; p->a = 0.0f; p->s = 0.0f; p->c = 1.0f; p->rng = 12345u;
}

static inline float plant_noise(Plant *p, float width) {
  p->rng = p->rng * 1664525u + 1013904223u;
  float u = (float)(p->rng >> 8) * (1.0f / 16777216.0f);
  return (u - 0.5f) * width;
}

static inline float plant_zd(const Plant *p) { return PLANT_DECK_A * p->s; }
static inline float plant_zd_dot(const Plant *p) { return PLANT_DECK_A * PLANT_DECK_W * p->c; }

/* One step under thrust u: semi-implicit Euler; the deck turns by ω·dt. */
static inline void plant_step(Plant *p, float u) {
  p->a = u / PLANT_MASS - PLANT_G;
  p->v = p->v + p->a * PLANT_DT;
  p->z = p->z + p->v * PLANT_DT;
  float s = PLANT_ROT_C * p->s + PLANT_ROT_S * p->c;
  float c = PLANT_ROT_C * p->c - PLANT_ROT_S * p->s;
  p->s = s; p->c = c;
}

#endif
