/* Output and exit through Arm semihosting (QEMU: -semihosting-config enable=on,target=native).
 *
 * Values are printed as the hexadecimal bits of their IEEE-754 representation (8 digits for float, 16 for
 * double): exact, and independent of printf's floating-point support (newlib-nano has none by default).
 * In Python: struct.unpack(">d", bytes.fromhex("3ff0000000000000"))[0] == 1.0 (">f" for 8 digits).
 */
#ifndef SEMIHOST_H
#define SEMIHOST_H

void sh_puts(const char *s);          /* buffered; flushed when full, by sh_flush and by sh_exit */
void sh_put_float(float x);           /* "xxxxxxxx\n": the bits of x */
void sh_put_double(double x);         /* "xxxxxxxxxxxxxxxx\n": the bits of x */
void sh_flush(void);
void sh_exit(int status);             /* flush, then stop QEMU: exit status 0 if status == 0, else 1 */

#endif /* SEMIHOST_H */
