#!/usr/bin/env python3
"""Print the Rust constants of src/law/libm_log.rs from this machine's libm.

glibc's log (sysdeps/ieee754/dbl-64/e_log.c, from Arm's optimized-routines) reads its
constants from the hidden object __log_data: ln2hi, ln2lo, poly[5], poly1[11], then
tab[128] of (invc, logc). The object has no exported symbol; its address comes from the
debug symbols of Debian's libc6-dbg (`nm` of the .debug file named by libm's build id).

    ci/glibc_log_table.py [LIBM] [ADDRESS]   (defaults: Debian 12's libm.so.6, 0xab3a0)
"""
import struct
import sys

libm = sys.argv[1] if len(sys.argv) > 1 else "/usr/lib/x86_64-linux-gnu/libm.so.6"
addr = int(sys.argv[2], 0) if len(sys.argv) > 2 else 0xAB3A0
data = open(libm, "rb").read()
# In Debian 12's libm the .rodata file offsets equal the virtual addresses.
d = struct.unpack_from("<274d", data, addr)
bits = lambda x: "0x%016x" % struct.unpack("<Q", struct.pack("<d", x))[0]
print("const LN2_HI: u64 = %s; // %s" % (bits(d[0]), d[0].hex()))
print("const LN2_LO: u64 = %s; // %s" % (bits(d[1]), d[1].hex()))
print("const POLY: [u64; 5] = [")
for x in d[2:7]:
    print("    %s, // %s" % (bits(x), x.hex()))
print("];")
print("const TABLE: [(u64, u64); 128] = [")
for i in range(128):
    inv, logc = d[18 + 2 * i], d[19 + 2 * i]
    print("    (%s, %s)," % (bits(inv), bits(logc)))
print("];")
