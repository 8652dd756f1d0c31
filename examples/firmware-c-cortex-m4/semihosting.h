/* ARM semihosting: what QEMU's -semihosting-config enable=on,target=native serves. */
#ifndef SEMIHOSTING_H
#define SEMIHOSTING_H

static inline int semihosting_call(int op, const void *arg) {
  register int r0 __asm__("r0") = op;
  register const void *r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

/* SYS_WRITE0: a NUL-terminated string to the host's stdout. */
static inline void semihosting_write0(const char *s) { semihosting_call(0x04, s); }

/* SYS_EXIT: ADP_Stopped_ApplicationExit (QEMU exits 0) or RunTimeErrorUnknown (exits 1). */
static inline __attribute__((noreturn)) void semihosting_exit(int code) {
  semihosting_call(0x18, (const void *)(code == 0 ? 0x20026 : 0x20023));
  for (;;) {
  }
}

#endif
