/* examples/firmware_mcu/board.h: what main.c needs from a board: a cycle-ish counter, text output
 * and an exit status. board_mps2.c (QEMU mps2-an386, semihosting, SysTick) and board_host.c
 * (stdout, a nanosecond clock) implement the primitives; board_common.c formats. */
#ifndef FIRMWARE_MCU_BOARD_H
#define FIRMWARE_MCU_BOARD_H

#include <stdint.h>

void board_init(void);
/* A free-running counter and the counts from start to end (the board's unit: board_report_counter). */
uint32_t board_counter(void);
uint32_t board_counter_elapsed(uint32_t start, uint32_t end);
/* Prints the counter's unit and, on the MCU, a calibration run of a known number of instructions. */
void board_report_counter(void);
void board_write(const char* text);
void board_exit(int status);

/* "key value" lines (board_common.c). Floats as their IEEE-754 bit pattern, 0x%08x. */
void board_print_line(const char* key, const char* value);
void board_print_int(const char* key, long value);
void board_print_float(const char* key, float value);

#endif
