/* examples/firmware_mcu/board_mps2.c: a bare-metal board for QEMU's mps2-an386 (Cortex-M4 with
 * FPU): vector table and reset handler (copy .data, zero .bss, run the constructors, enable the
 * FPU), ARM semihosting for output and exit, SysTick as the counter. Linker script: mps2_an386.ld.
 *
 * Under `qemu-system-arm -icount shift=0` each instruction advances virtual time by exactly
 * 2^0 = 1 ns and SysTick (processor clock) counts that virtual time at the board's clock, so its
 * counts are instructions times a fixed ratio; board_report_counter() measures that ratio on a
 * loop of known length. */
#include <stdint.h>

#include "board.h"

/* ---- semihosting (ARM DUI 0471: bkpt 0xab, r0 = operation, r1 = argument) ------------------ */
#define SYS_WRITE0 0x04
#define SYS_EXIT 0x18
#define ADP_STOPPED_APPLICATION_EXIT 0x20026
#define ADP_STOPPED_RUN_TIME_ERROR 0x20023

static uint32_t semihost(uint32_t operation, const void* argument) {
  register uint32_t r0 __asm__("r0") = operation;
  register const void* r1 __asm__("r1") = argument;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void board_write(const char* text) { semihost(SYS_WRITE0, text); }

void board_exit(int status) {
  /* The A32/T32 SYS_EXIT has no exit code: QEMU exits 0 on ApplicationExit, 1 otherwise. */
  semihost(SYS_EXIT, (const void*)(uintptr_t)(status == 0 ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUN_TIME_ERROR));
  for (;;) {
  }
}

/* ---- SysTick (ARMv7-M: SYST_CSR, SYST_RVR, SYST_CVR), a 24-bit down-counter ------------------ */
#define SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t*)0xE000E018u)
#define CPACR (*(volatile uint32_t*)0xE000ED88u)

void board_init(void) {
  SYST_RVR = 0x00FFFFFFu;
  SYST_CVR = 0u;
  SYST_CSR = 0x5u; /* ENABLE | CLKSOURCE (processor clock), no interrupt */
}

uint32_t board_counter(void) { return SYST_CVR; }

uint32_t board_counter_elapsed(uint32_t start, uint32_t end) { return (start - end) & 0x00FFFFFFu; }

void board_report_counter(void) {
  /* 2 instructions per iteration (subs, bne) */
  const uint32_t iterations = 500000u;
  uint32_t n = iterations;
  const uint32_t c0 = board_counter();
  __asm__ volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(n) : : "cc");
  const uint32_t counts = board_counter_elapsed(c0, board_counter());
  board_print_line("counter_unit", "systick");
  board_print_int("calibration_instructions", (long)(2u * iterations));
  board_print_int("calibration_counts", (long)counts);
}

/* ---- startup ----------------------------------------------------------------------------------- */
extern uint32_t __data_load__[], __data_start__[], __data_end__[], __bss_start__[], __bss_end__[], __stack_top__[];
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);
int main(void);

void Reset_Handler(void) {
  for (uint32_t *src = __data_load__, *dst = __data_start__; dst < __data_end__;) *dst++ = *src++;
  for (uint32_t* dst = __bss_start__; dst < __bss_end__;) *dst++ = 0u;
  CPACR |= 0xFu << 20; /* CP10, CP11: full access to the FPU */
  __asm__ volatile("dsb\n isb" ::: "memory");
  for (void (**f)(void) = __init_array_start; f < __init_array_end; ++f) (*f)();
  board_exit(main());
}

static void Fault_Handler(void) {
  board_write("fault\n");
  board_exit(1);
}

/* Initial stack pointer, reset, NMI, HardFault, MemManage, BusFault, UsageFault. */
__attribute__((section(".vectors"), used)) static void (*const vectors[])(void) = {(void (*)(void))__stack_top__,
                                                                                   Reset_Handler,
                                                                                   Fault_Handler,
                                                                                   Fault_Handler,
                                                                                   Fault_Handler,
                                                                                   Fault_Handler,
                                                                                   Fault_Handler};
