/* examples/firmware_mcu/board_host.c: the host board of main.c (the float reference run):
 * stdout, CLOCK_MONOTONIC nanoseconds as the counter. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "board.h"

void board_init(void) {}

uint32_t board_counter(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (uint32_t)((uint64_t)t.tv_sec * 1000000000u + (uint64_t)t.tv_nsec);
}

uint32_t board_counter_elapsed(uint32_t start, uint32_t end) { return end - start; }

void board_report_counter(void) { board_print_line("counter_unit", "ns"); }

void board_write(const char* text) { fputs(text, stdout); }

void board_exit(int status) {
  fflush(stdout);
  exit(status);
}
