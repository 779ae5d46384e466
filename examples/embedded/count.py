#!/usr/bin/env python3
"""Counts the instructions of one controller step of the embedded example.

Runs the linked thumbv7em-none-eabihf program in the Unicorn CPU emulator
(pip install unicorn) from its reset vector, counts the instructions
executed inside each call of `tsfuzzy_control_step` (callees included) for
the first SAMPLES samples, and prints the minimum, median and maximum. It
also checks, against the ELF's symbols, that the loop it emulates is the
program's own. Instruction counts are exact for the emulated code; cycles
on a real Cortex-M4F differ (wait states, multi-cycle loads, 14-cycle
VDIV/VSQRT), which is why the program also reads the DWT cycle counter.
It also reports the peak stack use (reset frame, loop, controller and plant)
and, after running the whole 10 s at full speed, the final state.

usage: count.py ELF [SAMPLES]
"""
import os
import statistics
import struct
import subprocess
import sys
import tempfile

from unicorn import (UC_ARCH_ARM, UC_HOOK_CODE, UC_HOOK_MEM_WRITE, UC_MODE_MCLASS,
                     UC_MODE_THUMB, Uc)
from unicorn.arm_const import (UC_ARM_REG_FPEXC, UC_ARM_REG_LR, UC_ARM_REG_PC,
                               UC_ARM_REG_SP, UC_CPU_ARM_CORTEX_M4)

elf = sys.argv[1]
samples = int(sys.argv[2]) if len(sys.argv) > 2 else 200

syms = {}
for line in subprocess.run(["llvm-nm", elf], capture_output=True, text=True, check=True).stdout.splitlines():
    parts = line.split()
    if len(parts) == 3:
        syms[parts[2]] = int(parts[0], 16)
step = syms["tsfuzzy_control_step"] & ~1
results = syms["RESULTS"]

with tempfile.TemporaryDirectory() as tmp:
    image = os.path.join(tmp, "flash.bin")
    subprocess.run(["llvm-objcopy", "-O", "binary", "--only-section=.vector_table",
                    "--only-section=.text", "--only-section=.rodata", elf, image], check=True)
    with open(image, "rb") as f:
        flash = f.read()

FLASH, RAM = 0x0800_0000, 0x2000_0000
uc = Uc(UC_ARCH_ARM, UC_MODE_THUMB | UC_MODE_MCLASS)
uc.ctl_set_cpu_model(UC_CPU_ARM_CORTEX_M4)
uc.mem_map(FLASH, 256 * 1024)
uc.mem_map(RAM, 64 * 1024)
uc.mem_map(0xE000_0000, 0x10_0000)  # system control space (CPACR, DWT)
uc.mem_write(FLASH, flash)
sp = int.from_bytes(flash[0:4], "little")
reset = int.from_bytes(flash[4:8], "little")
uc.reg_write(UC_ARM_REG_SP, sp)
# the emulator does not model CPACR: switch the FPU on as reset() does
uc.reg_write(UC_ARM_REG_FPEXC, 0x4000_0000)

counts, state = [], {"in": False, "ret": 0, "n": 0, "low": sp}


def hook(uc, address, size, _):
    state["low"] = min(state["low"], uc.reg_read(UC_ARM_REG_SP))
    if not state["in"]:
        if address == step:
            state.update({"in": True, "ret": uc.reg_read(UC_ARM_REG_LR) & ~1, "n": 0})
        else:
            return
    if address == state["ret"]:
        counts.append(state["n"])
        state["in"] = False
        if len(counts) >= samples:
            uc.emu_stop()
        return
    state["n"] += 1


def word(i):
    return int.from_bytes(uc.mem_read(results + 4 * i, 4), "little")


def run(**kw):
    try:
        uc.emu_start(uc.reg_read(UC_ARM_REG_PC) | 1, 0, **kw)
    except Exception as e:
        sys.exit(f"emulation failed at pc {uc.reg_read(UC_ARM_REG_PC):#x}: {e}")


# the first SAMPLES steps, every instruction counted
code = uc.hook_add(UC_HOOK_CODE, hook)
uc.reg_write(UC_ARM_REG_PC, reset)
run(count=200_000_000)
if len(counts) < samples or word(4) != len(counts):
    sys.exit(f"emulation stopped after {len(counts)} steps (program counted {word(4)})")
print(f"{elf}: {len(counts)} controller steps, instructions per step: "
      f"min {min(counts)}, median {statistics.median(counts):.0f}, max {max(counts)}; "
      f"peak stack {sp - state['low']} bytes")

# the rest of the 10 s at full speed, until the program sets its done flag
uc.hook_del(code)
uc.hook_add(UC_HOOK_MEM_WRITE, lambda uc, *_: uc.emu_stop(), begin=results + 28, end=results + 31)
run(count=2_000_000_000)
if word(7) != 1 or word(6) != 0:
    sys.exit(f"the program did not finish cleanly (done {word(7)}, status {word(6)})")
z = [struct.unpack("<f", struct.pack("<I", word(i)))[0] for i in range(4)]
print(f"samples {word(4)}, final z = {z}")
print("final z bits = " + " ".join(f"{word(i):08x}" for i in range(4)))
