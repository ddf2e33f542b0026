/* Startup for a bare-metal Cortex-M4F (QEMU mps2-an386): vector table, reset handler, fault handler.
 *
 * Reset_Handler enables the FPU (the generated --real float code and the hard-float ABI need it), copies
 * .data from its load address, zeroes .bss, calls main() and reports its return value to the simulator
 * through semihosting. Any fault prints a line and exits with status 1, so a crash cannot hang a test.
 * Symbols come from mps2-an386.ld.
 */
#include <stdint.h>
#include <string.h>

#include "semihost.h"

extern uint32_t __data_load__[], __data_start__[], __data_end__[], __bss_start__[], __bss_end__[], __stack_top__[];

int main(void);
void Reset_Handler(void);
void Fault_Handler(void);

typedef void (*handler)(void);

/* Initial stack pointer, then the 15 system exceptions (no interrupt is enabled, so no IRQ entries). */
struct vector_table {
    uint32_t *stack_top;
    handler exceptions[15];
};

__attribute__((section(".vectors"), used)) static const struct vector_table vectors = {
    __stack_top__,
    {
        Reset_Handler,
        Fault_Handler, /* NMI */
        Fault_Handler, /* HardFault */
        Fault_Handler, /* MemManage */
        Fault_Handler, /* BusFault */
        Fault_Handler, /* UsageFault */
        0, 0, 0, 0,    /* reserved */
        Fault_Handler, /* SVCall */
        Fault_Handler, /* DebugMonitor */
        0,             /* reserved */
        Fault_Handler, /* PendSV */
        Fault_Handler, /* SysTick */
    },
};

#define CPACR (*(volatile uint32_t *)0xE000ED88u)

void Reset_Handler(void)
{
    /* Full access to coprocessors 10 and 11 (the FPU) before any floating-point instruction. */
    CPACR |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");

    memcpy(__data_start__, __data_load__, (size_t)((uintptr_t)__data_end__ - (uintptr_t)__data_start__));
    memset(__bss_start__, 0, (size_t)((uintptr_t)__bss_end__ - (uintptr_t)__bss_start__));

    sh_exit(main());
}

void Fault_Handler(void)
{
    sh_puts("\nfault\n");
    sh_exit(1);
}
