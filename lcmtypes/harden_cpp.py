#!/usr/bin/env python3
"""Hardens lcm-gen 1.5.3 C++ decoders against hostile input (found by test/fuzz/fuzz_lcm_decode):
 - a string length <= 0 reaches std::string::assign(ptr, len - 1) and throws std::length_error
   (an uncaught exception in a subscriber = a crashed process): reject it instead;
 - a variable array count is only bounded by what resize() can allocate (a hostile count of 10^8
   value-initialises gigabytes): reject counts larger than the bytes left, since every element
   takes at least one byte.
usage: harden_cpp.py IN.hpp OUT.hpp"""
import re
import sys

src = open(sys.argv[1]).read()
out, n_str = re.subn(r"if\((__\w+_len__) > maxlen - pos\) return -1;",
                     r"if(\1 <= 0 || \1 > maxlen - pos) return -1;", src)
out, n_arr = re.subn(r"(\n(\s*)try \{\n\s*this->(\w+)\.resize\(this->(\w+)\);)",
                     r"\n\2if(this->\4 < 0 || this->\4 > maxlen - pos) return -1;\1", out)
if "resize(" in src and n_arr == 0:
    sys.exit(f"harden_cpp.py: {sys.argv[1]}: resize() pattern not found; lcm-gen output changed")
open(sys.argv[2], "w").write(out)
