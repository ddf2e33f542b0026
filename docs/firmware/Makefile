# Run eomgen's generated C on a Cortex-M4F under QEMU (machine mps2-an386), output through semihosting.
#
#   eomgen generate robots/saha_puma.yaml --target c --real float --out eom/
#   make run                       # builds prog.elf, runs it; prints tau as IEEE bits on stderr
#   make run 2>&1 | python3 decode.py
#
# ROBOT is the generated file's name, EOM the folder it was written to, MAIN the program calling it.
ROBOT ?= saha_puma
EOM ?= eom
MAIN ?= main.c

CC = arm-none-eabi-gcc
ARCH = -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
STRICT = -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror
CFLAGS = $(ARCH) -Os $(STRICT) -ffunction-sections -fdata-sections -I$(EOM) -I.
LDFLAGS = $(ARCH) -nostartfiles -T mps2-an386.ld -Wl,--gc-sections --specs=nano.specs
LDLIBS = -lm
QEMU = qemu-system-arm -M mps2-an386 -nographic -semihosting-config enable=on,target=native

OBJS = startup.o semihost.o $(MAIN:.c=.o) $(EOM)/$(ROBOT).o

prog.elf: $(OBJS) mps2-an386.ld
	$(CC) $(LDFLAGS) $(OBJS) $(LDLIBS) -o $@

%.o: %.c $(EOM)/$(ROBOT).h semihost.h
	$(CC) $(CFLAGS) -c $< -o $@

run: prog.elf
	$(QEMU) -kernel prog.elf

clean:
	rm -f $(OBJS) prog.elf

.PHONY: run clean
