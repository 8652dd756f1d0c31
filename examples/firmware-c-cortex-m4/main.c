/*
 * The C ABI on a Cortex-M4F, as a PX4 or ArduPilot module would call it: a static
 * QuadlandLander (caller-owned, no heap), the default configuration, one
 * quadland_lander_step per 100 Hz period, on the plant of crates/quadland-ffi/c/plant.h.
 * The trace goes to the host over semihosting; scripts/firmware-c-qemu.sh requires it to
 * equal the host C test's (and so the Rust API's) byte for byte. Then the stack high-water
 * mark (RAM painted at start, scanned after the landing) and the result.
 */
#include <stdint.h>

/* Instructions per step: SysTick on the processor clock counts down once per 40 ns of
   virtual time (mps2's 25 MHz SYSCLK), and under `qemu-system-arm -icount shift=0` every
   instruction takes exactly 1 ns, so a step's instructions are 40 × its ticks (±40).
   Without -icount the counts mean nothing and are not printed as such. */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define NS_PER_TICK 40u

typedef struct {
  uint32_t steps;
  uint64_t ticks;
  uint32_t max_ticks;
} StepCost;
static StepCost cost[5]; /* by the mode before the step (QuadlandMode) */
static uint32_t tick0;

static inline void step_begin(void) { tick0 = SYST_CVR; }
static inline void step_end(int mode) {
  uint32_t t = (tick0 - SYST_CVR) & 0x00FFFFFFu;
  if (mode >= 0 && mode < 5) {
    cost[mode].steps++;
    cost[mode].ticks += t;
    if (t > cost[mode].max_ticks) cost[mode].max_ticks = t;
  }
}
#define FLIGHT_STEP_BEGIN() step_begin()
#define FLIGHT_STEP_END(mode) step_end((int)(mode))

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

static void report_cost(const char *name, const StepCost *c) {
  char line[128];
  char *w = line;
  if (c->steps == 0u) return;
  flight_str(&w, "instructions_per_step ");
  flight_str(&w, name);
  flight_str(&w, ": mean ");
  flight_u32(&w, (uint32_t)(c->ticks * NS_PER_TICK / c->steps));
  flight_str(&w, " max ");
  flight_u32(&w, c->max_ticks * NS_PER_TICK);
  flight_str(&w, " over ");
  flight_u32(&w, c->steps);
  flight_str(&w, " steps\n");
  *w = '\0';
  out(line);
}

/* The method checked against a loop of known length: 10^6 iterations of subs + bne. */
static void calibrate(void) {
  uint32_t n = 1000000u;
  uint32_t t0 = SYST_CVR;
  __asm__ volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
  uint32_t t = (t0 - SYST_CVR) & 0x00FFFFFFu;
  char line[96];
  char *w = line;
  flight_str(&w, "instructions_calibration: 2000000 counted as ");
  flight_u32(&w, t * NS_PER_TICK);
  *w++ = '\n';
  *w = '\0';
  out(line);
}

int main(void) {
  paint_stack();
  SYST_RVR = 0x00FFFFFFu;
  SYST_CVR = 0u;
  SYST_CSR = 5u; /* enabled, processor clock, no interrupt */
  calibrate();
  FlightOutcome o = flight_run(&lander, out);
  report_cost("hover", &cost[QUADLAND_MODE_HOVER]);
  report_cost("landing", &cost[QUADLAND_MODE_LANDING]);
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
