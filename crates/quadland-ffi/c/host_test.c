/*
 * The C ABI from C: bad inputs first (NULL, misaligned, uninitialised storage, invalid
 * configurations, NaN/Inf, dt <= 0: each must return its code and change nothing), then a
 * landing on the plant of plant.h. stdout is the flight's trace, one line per step (mode
 * and the thrust's bits, c/flight.h), which scripts/c-host.sh compares byte for byte with
 * the Rust API's (examples/c_twin.rs). Exit status 0 only when every check passed and the vehicle
 * landed softly.
 *
 *   cc -std=c11 -O2 -ffp-contract=off -Iinclude crates/quadland-ffi/c/host_test.c \
 *      target/debug/libquadland_ffi.a -lm -lpthread -ldl -o host_test
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "quadland.h"
#include "flight.h"

static int failures = 0;

#define CHECK(cond, ...)                                              \
  do {                                                                \
    if (!(cond)) {                                                    \
      fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond); \
      fprintf(stderr, __VA_ARGS__);                                   \
      fputc('\n', stderr);                                            \
      failures++;                                                     \
    }                                                                 \
  } while (0)

/* Static storage: zeroed, so "never initialised" until quadland_lander_init. */
static QuadlandLander lander;
static QuadlandLander snapshot;
static _Alignas(8) unsigned char raw[sizeof(QuadlandLander) + 8];

/* A failing step must leave the storage and the command as they were. */
static void step_fails(float dt, float accel, float y, bool valid, QuadlandStatus want,
                       const char *field) {
  QuadlandCommand cmd = {.thrust = 123.0f};
  QuadlandError err;
  memcpy(&snapshot, &lander, sizeof lander);
  QuadlandStatus s = quadland_lander_step(&lander, dt, accel, y, valid, &cmd, &err);
  CHECK(s == want, "status %d, want %d", (int)s, (int)want);
  CHECK(memcmp(&snapshot, &lander, sizeof lander) == 0, "the lander changed");
  CHECK(cmd.thrust == 123.0f, "the command was written");
  if (field != NULL) {
    CHECK(strcmp(err.field, field) == 0, "field '%s', want '%s'", err.field, field);
    CHECK(err.message[0] != '\0', "no message");
  }
}

static void bad_inputs(void) {
  QuadlandConfig cfg = quadland_config_default();
  QuadlandConfig bad;
  QuadlandError err;
  QuadlandCommand cmd;
  QuadlandMode mode;
  char text[128];

  CHECK(sizeof(QuadlandLander) == QUADLAND_LANDER_SIZE, "size %zu", sizeof(QuadlandLander));
  CHECK(_Alignof(QuadlandLander) <= QUADLAND_LANDER_ALIGN, "align");
  CHECK(quadland_config_validate(&cfg, &err) == QUADLAND_STATUS_OK, "default config");

  /* NULL pointers. */
  CHECK(quadland_lander_init(NULL, &cfg, &err) == QUADLAND_STATUS_NULL_POINTER, "init(NULL)");
  CHECK(quadland_lander_init(&lander, NULL, &err) == QUADLAND_STATUS_NULL_POINTER,
        "init(config NULL)");
  CHECK(quadland_config_validate(NULL, NULL) == QUADLAND_STATUS_NULL_POINTER, "validate(NULL)");
  CHECK(quadland_lander_step(NULL, 0.01f, 0.0f, 1.0f, true, &cmd, &err) ==
            QUADLAND_STATUS_NULL_POINTER,
        "step(NULL)");
  CHECK(quadland_lander_request_landing(NULL) == QUADLAND_STATUS_NULL_POINTER, "request(NULL)");
  CHECK(quadland_lander_mode(NULL, &mode) == QUADLAND_STATUS_NULL_POINTER, "mode(NULL)");

  /* Storage that was never initialised. */
  CHECK(quadland_lander_step(&lander, 0.01f, 0.0f, 1.0f, true, &cmd, &err) ==
            QUADLAND_STATUS_NOT_INITIALISED,
        "step before init");
  CHECK(strstr(err.message, "not initialised") != NULL, "message '%s'", err.message);

  /* Misaligned storage. */
  QuadlandLander *mis = (QuadlandLander *)(void *)(raw + 1);
  CHECK(quadland_lander_init(mis, &cfg, &err) == QUADLAND_STATUS_MISALIGNED, "misaligned init");
  CHECK(quadland_lander_step(mis, 0.01f, 0.0f, 1.0f, true, &cmd, &err) ==
            QUADLAND_STATUS_MISALIGNED,
        "misaligned step");

  /* Invalid configurations name the field and the bound, and initialise nothing. */
  bad = cfg;
  bad.flare_speed = -1.0f;
  CHECK(quadland_config_validate(&bad, &err) == QUADLAND_STATUS_INVALID_CONFIG, "flare_speed");
  CHECK(strcmp(err.field, "flare_speed") == 0, "field '%s'", err.field);
  CHECK(err.bound[0] != '\0' && err.value == -1.0, "bound '%s' value %g", err.bound, err.value);
  fprintf(stderr, "invalid config reported as: %s\n", err.message);
  CHECK(quadland_lander_init(&lander, &bad, &err) == QUADLAND_STATUS_INVALID_CONFIG, "init");
  CHECK(quadland_lander_step(&lander, 0.01f, 0.0f, 1.0f, true, &cmd, &err) ==
            QUADLAND_STATUS_NOT_INITIALISED,
        "a refused init initialised the storage");
  bad = cfg;
  bad.arc.mass = NAN;
  CHECK(quadland_lander_init(&lander, &bad, &err) == QUADLAND_STATUS_INVALID_CONFIG, "NaN mass");
  CHECK(strcmp(err.field, "mass") == 0, "field '%s'", err.field);
  bad = cfg;
  bad.limits.a_max = INFINITY;
  CHECK(quadland_config_validate(&bad, &err) == QUADLAND_STATUS_INVALID_CONFIG, "Inf a_max");
  bad = cfg;
  bad.arc.u_max = 0.5f * cfg.arc.mass * 9.81f; /* cannot hover: an impossible limit */
  CHECK(quadland_config_validate(&bad, &err) == QUADLAND_STATUS_INVALID_CONFIG, "u_max < mg");

  /* A valid lander; bad step inputs change nothing. */
  CHECK(quadland_lander_init(&lander, &cfg, &err) == QUADLAND_STATUS_OK, "init: %s", err.message);
  CHECK(quadland_lander_diagnostics(&lander, &(QuadlandDiagnostics){0}) ==
            QUADLAND_STATUS_NOT_INITIALISED,
        "diagnostics before the first step");
  step_fails(0.01f, NAN, 1.0f, true, QUADLAND_STATUS_INVALID_INPUT, "accel");
  step_fails(0.01f, INFINITY, 1.0f, true, QUADLAND_STATUS_INVALID_INPUT, "accel");
  step_fails(0.01f, 0.0f, NAN, true, QUADLAND_STATUS_INVALID_INPUT, "rel_distance");
  step_fails(0.0f, 0.0f, 1.0f, true, QUADLAND_STATUS_INVALID_INPUT, "dt");
  step_fails(-0.01f, 0.0f, 1.0f, true, QUADLAND_STATUS_INVALID_INPUT, "dt");
  step_fails(NAN, 0.0f, 1.0f, true, QUADLAND_STATUS_INVALID_INPUT, "dt");
  step_fails(5.0f, 0.0f, 1.0f, true, QUADLAND_STATUS_INVALID_INPUT, "dt");
  step_fails(0.01f, 1.0e6f, 1.0f, true, QUADLAND_STATUS_INVALID_INPUT, "accel");
  memcpy(&snapshot, &lander, sizeof lander);
  CHECK(quadland_lander_step(&lander, 0.0f, 0.0f, 1.0f, true, &cmd, NULL) ==
            QUADLAND_STATUS_INVALID_INPUT,
        "a NULL error record is allowed");
  CHECK(quadland_lander_step(&lander, 0.01f, 0.0f, 1.0f, true, NULL, &err) ==
            QUADLAND_STATUS_NULL_POINTER,
        "step(command NULL)");
  CHECK(memcmp(&snapshot, &lander, sizeof lander) == 0, "a refused step changed the lander");

  /* A missing measurement is not an error (NaN is not read when not valid). */
  CHECK(quadland_lander_step(&lander, 0.01f, 0.0f, NAN, false, &cmd, &err) == QUADLAND_STATUS_OK,
        "step without a measurement: %s", err.message);
  CHECK(cmd.mode == QUADLAND_MODE_HOVER, "mode %d", (int)cmd.mode);
  CHECK(quadland_lander_mode(&lander, &mode) == QUADLAND_STATUS_OK && mode == QUADLAND_MODE_HOVER,
        "mode");
  CHECK(quadland_lander_mode(&lander, NULL) == QUADLAND_STATUS_NULL_POINTER, "mode(out NULL)");
  CHECK(quadland_lander_request_landing(&lander) == QUADLAND_STATUS_OK, "request");
  CHECK(quadland_lander_step(&lander, 0.01f, 0.0f, 3.0f, true, &cmd, &err) == QUADLAND_STATUS_OK,
        "step");
  CHECK(quadland_waiting_text(&lander, text, sizeof text) == QUADLAND_STATUS_OK, "waiting text");
  CHECK(strcmp(text, "collecting hover data") == 0, "waiting '%s'", text);
  CHECK(quadland_waiting_text(&lander, text, 4) == QUADLAND_STATUS_TRUNCATED, "truncated");
  CHECK(strcmp(text, "col") == 0, "truncated to '%s'", text);
  CHECK(quadland_waiting_text(&lander, NULL, 16) == QUADLAND_STATUS_NULL_POINTER, "text(NULL)");
  CHECK(quadland_lander_cancel_landing(&lander) == QUADLAND_STATUS_OK, "cancel");
}

static void to_stdout(const char *text) { fputs(text, stdout); }

int main(void) {
  bad_inputs();
  FlightOutcome o = flight_run(&lander, to_stdout);
  if (failures > 0) {
    fprintf(stderr, "%d check(s) failed\n", failures);
    return 1;
  }
  int soft = o.landed && !o.failed && fabsf(o.rel_speed) <= 0.15f;
  fprintf(stderr, "%s after %u steps, relative speed %.4f m/s\n",
          soft ? "landed softly" : "did not land softly", (unsigned)o.steps, (double)o.rel_speed);
  return soft ? 0 : 1;
}
