/* Arm semihosting for a bare-metal Cortex-M: SYS_WRITE0 for text, SYS_EXIT to stop the simulator.
 * No C library needed (no printf, no heap). */
#include <stdint.h>
#include <string.h>

#include "semihost.h"

#define SYS_WRITE0 0x04u
#define SYS_EXIT 0x18u
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u
#define ADP_STOPPED_RUNTIME_ERROR_UNKNOWN 0x20023u

/* On M-profile cores a semihosting call is BKPT 0xAB with the operation in r0 and its argument in r1. */
static uintptr_t semihost(uintptr_t op, uintptr_t arg)
{
    register uintptr_t r0 __asm__("r0") = op;
    register uintptr_t r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static char buffer[1024];
static unsigned used;

void sh_flush(void)
{
    if (used > 0u) {
        buffer[used] = '\0';
        (void)semihost(SYS_WRITE0, (uintptr_t)buffer);
        used = 0u;
    }
}

void sh_puts(const char *s)
{
    while (*s != '\0') {
        if (used + 1u >= sizeof buffer) {
            sh_flush();
        }
        buffer[used++] = *s++;
    }
}

static void put_hex(uint64_t bits, unsigned digits)
{
    static const char hex[] = "0123456789abcdef";
    char line[18];
    unsigned k;

    for (k = 0u; k < digits; ++k) {
        line[k] = hex[(bits >> (4u * (digits - 1u - k))) & 0xFu];
    }
    line[digits] = '\n';
    line[digits + 1u] = '\0';
    sh_puts(line);
}

void sh_put_float(float x)
{
    uint32_t bits;
    memcpy(&bits, &x, sizeof bits);
    put_hex(bits, 8u);
}

void sh_put_double(double x)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    put_hex(bits, 16u);
}

void sh_exit(int status)
{
    sh_flush();
    (void)semihost(SYS_EXIT, status == 0 ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUNTIME_ERROR_UNKNOWN);
    for (;;) {
    }
}
