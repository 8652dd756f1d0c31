/*
 * The C ABI on a Cortex-M4F, as a PX4 or ArduPilot module would call it: a static
 * QuadlandLander (caller-owned, no heap), the default configuration, one
 * quadland_lander_step per 100 Hz period, on the plant of crates/quadland-ffi/c/plant.h.
 * The trace goes to the host over semihosting; scripts/firmware-c-qemu.sh requires it to
 * equal the host C test's (and so the Rust API's) byte for byte. Then the stack high-water
 * mark (RAM painted at start, scanned after the landing) and the result.
 */
#include <stdint.h>

#include "flight.h"
#include "semihosting.h"

extern uint32_t _ebss;
static QuadlandLander lander;

#define PAINT 0x5AFEC0DEu

static void out(const char *s) { semihosting_write0(s); }

static __attribute__((noinline)) void paint_stack(void) {
  uint32_t here;
  for (volatile uint32_t *p = &_ebss; p < (uint32_t *)((uintptr_t)&here - 256u); p++) *p = PAINT;
}

static uint32_t stack_high_water(void) {
  extern uint32_t _estack;
  volatile uint32_t *p = &_ebss;
  while (p < &_estack && *p == PAINT) p++;
  return (uint32_t)((uintptr_t)&_estack - (uintptr_t)p);
}

int main(void) {
  paint_stack();
  FlightOutcome o = flight_run(&lander, out);
  char line[96];
  char *w = line;
  flight_str(&w, "stack_high_water_bytes=");
  flight_u32(&w, stack_high_water());
  flight_str(&w, " lander_storage_bytes=");
  flight_u32(&w, (uint32_t)sizeof lander);
  *w++ = '\n';
  *w = '\0';
  out(line);
  float v = o.rel_speed < 0.0f ? -o.rel_speed : o.rel_speed;
  int soft = o.landed && !o.failed && v <= 0.15f;
  out(soft ? "RESULT: PASS\n" : "RESULT: FAIL\n");
  return soft ? 0 : 1;
}
