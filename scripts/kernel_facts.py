#!/usr/bin/env python3
"""The registered kernels and their facts, from `shearbench kernels --json`.

Usage: scripts/kernel_facts.py SHEARBENCH
Prints the kernel names in display order, separated by spaces (for the gnuplot
scripts' `kernels`). Imported: kernel_facts(shearbench) gives the list of
kernels in display order, each a dict with name, description, max_threads,
crosscheck_tolerance, precision, thread_invariant, precision_twin (or None),
display_order and schemes.
"""
import json
import subprocess
import sys


def kernel_facts(shearbench):
    output = subprocess.run([shearbench, "kernels", "--json"], check=True, capture_output=True, text=True).stdout
    return sorted(json.loads(output)["kernels"], key=lambda k: k["display_order"])


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    print(" ".join(k["name"] for k in kernel_facts(sys.argv[1])))
