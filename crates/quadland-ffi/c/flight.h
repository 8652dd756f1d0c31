/*
 * The landing both C programs fly (the host test, c/host_test.c, and the Cortex-M4F
 * firmware, examples/firmware-c-cortex-m4): the plant of plant.h under the C ABI, with the
 * trace written through a caller's sink, one line per step ("k mode thrust-bits"), one per
 * mode change ("change k from->to reason-code reason-text") and the contact ("contact k
 * relative-speed-bits"). No printf: the firmware has no C library. examples/c_twin.rs
 * prints the same trace from the Rust API.
 */
#ifndef QUADLAND_TEST_FLIGHT_H
#define QUADLAND_TEST_FLIGHT_H

#include <stdint.h>
#include <string.h>

#include "plant.h"
#include "quadland.h"

typedef void (*flight_sink)(const char *text);

/* Hooks around each quadland_lander_step (the firmware counts instructions with them);
   `mode` is the mode before the step. Nothing by default. */
#ifndef FLIGHT_STEP_BEGIN
#define FLIGHT_STEP_BEGIN()
#endif
#ifndef FLIGHT_STEP_END
#define FLIGHT_STEP_END(mode) ((void)(mode))
#endif

/* Appends the decimal digits of v to *p. */
static inline void flight_u32(char **p, uint32_t v) {
  char d[10];
  int n = 0;
  do {
    d[n++] = (char)('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  while (n > 0) *(*p)++ = d[--n];
}

/* Appends v as 8 lowercase hex digits. */
static inline void flight_hex(char **p, uint32_t v) {
  for (int i = 7; i >= 0; i--) *(*p)++ = "0123456789abcdef"[(v >> (4 * i)) & 0xfu];
}

static inline void flight_str(char **p, const char *s) {
  while (*s) *(*p)++ = *s++;
}

static inline uint32_t flight_bits(float f) {
  uint32_t b;
  memcpy(&b, &f, sizeof b);
  return b;
}

/* The outcome of a flight. */
typedef struct {
  int landed;      /* 1 when the plant met the deck */
  uint32_t steps;  /* steps flown */
  float rel_speed; /* relative speed at the contact, m/s (0 without one) */
  int failed;      /* 1 when a call returned an error */
} FlightOutcome;

/* Flies the landing on `lander` (initialised here with the default configuration, the
   hover fit spread over the steps as a flight controller's control task needs it: one
   pass over the hover window a step instead of the whole fit in one). */
static inline FlightOutcome flight_run(QuadlandLander *lander, flight_sink out) {
  FlightOutcome o = {0, 0, 0.0f, 0};
  QuadlandConfig cfg = quadland_config_default();
  cfg.fit_passes_per_step = 1;
  QuadlandError err;
  QuadlandCommand cmd;
  Plant p;
  char line[192];
  if (quadland_lander_init(lander, &cfg, &err) != QUADLAND_STATUS_OK) {
    out("init failed: ");
    out(err.message);
    out("\n");
    o.failed = 1;
    return o;
  }
  plant_init(&p);
  QuadlandMode mode = QUADLAND_MODE_HOVER;
  for (uint32_t k = 0; k < PLANT_MAX_STEPS; k++) {
    if (k == PLANT_REQUEST_STEP) quadland_lander_request_landing(lander);
    float y = (p.z - plant_zd(&p)) + plant_noise(&p, PLANT_RANGE_NOISE);
    float a = p.a + plant_noise(&p, PLANT_ACCEL_NOISE);
    FLIGHT_STEP_BEGIN();
    QuadlandStatus st = quadland_lander_step(lander, PLANT_DT, a, y, true, &cmd, &err);
    FLIGHT_STEP_END(mode);
    if (st != QUADLAND_STATUS_OK) {
      out("step failed: ");
      out(err.message);
      out("\n");
      o.failed = 1;
      return o;
    }
    char *w = line;
    flight_u32(&w, k);
    *w++ = ' ';
    flight_u32(&w, (uint32_t)cmd.mode);
    *w++ = ' ';
    flight_hex(&w, flight_bits(cmd.thrust));
    *w++ = '\n';
    *w = '\0';
    out(line);
    if (cmd.changed) {
      char why[96];
      quadland_reason_text(lander, why, sizeof why);
      w = line;
      flight_str(&w, "change ");
      flight_u32(&w, k);
      *w++ = ' ';
      flight_u32(&w, (uint32_t)cmd.from);
      flight_str(&w, "->");
      flight_u32(&w, (uint32_t)cmd.mode);
      *w++ = ' ';
      flight_u32(&w, (uint32_t)cmd.reason);
      *w++ = ' ';
      flight_str(&w, why);
      *w++ = '\n';
      *w = '\0';
      out(line);
    }
    mode = cmd.mode;
    plant_step(&p, cmd.thrust);
    o.steps = k + 1;
    if (p.z - plant_zd(&p) <= 0.0f) {
      o.landed = 1;
      o.rel_speed = p.v - plant_zd_dot(&p);
      w = line;
      flight_str(&w, "contact ");
      flight_u32(&w, k);
      *w++ = ' ';
      flight_hex(&w, flight_bits(o.rel_speed));
      *w++ = '\n';
      *w = '\0';
      out(line);
      return o;
    }
  }
  out("no contact\n");
  return o;
}

#endif
