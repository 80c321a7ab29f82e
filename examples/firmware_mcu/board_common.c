/* examples/firmware_mcu/board_common.c: "key value" lines over board_write(), without printf (whose
 * newlib version links the heap). */
#include <string.h>

#include "board.h"

static void write_line(const char* key, const char* value) {
  board_write(key);
  board_write(" ");
  board_write(value);
  board_write("\n");
}

void board_print_line(const char* key, const char* value) { write_line(key, value); }

void board_print_int(const char* key, long value) {
  char text[24];
  char* p = text + sizeof text - 1;
  unsigned long magnitude = value < 0 ? 0ul - (unsigned long)value : (unsigned long)value;
  *p = '\0';
  do {
    *--p = (char)('0' + magnitude % 10u);
    magnitude /= 10u;
  } while (magnitude);
  if (value < 0) *--p = '-';
  write_line(key, p);
}

void board_print_float(const char* key, float value) {
  static const char digits[] = "0123456789abcdef";
  uint32_t bits;
  char text[11];
  memcpy(&bits, &value, sizeof bits);
  text[0] = '0';
  text[1] = 'x';
  for (int i = 0; i < 8; ++i) text[2 + i] = digits[(bits >> (28 - 4 * i)) & 0xfu];
  text[10] = '\0';
  write_line(key, text);
}
