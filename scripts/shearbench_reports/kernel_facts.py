"""The registered kernels and their facts, from `shearbench kernels --json`.

Usage: python3 -m shearbench_reports.kernel_facts --shearbench SHEARBENCH   (or SHEARBENCH in the environment)
Prints the kernel names in display order, separated by spaces (for the gnuplot
scripts' `kernels`). Imported: kernel_facts(shearbench) gives the list of
kernels in display order, each a dict with name, description, max_threads,
crosscheck_tolerance, precision, thread_invariant, precision_twin (or None),
display_order and schemes.
"""
import argparse
import json
import subprocess

from shearbench_reports.programs import add_program_argument, resolve_program


def kernel_facts(shearbench):
    output = subprocess.run([shearbench, "kernels", "--json"], check=True, capture_output=True, text=True).stdout
    return sorted(json.loads(output)["kernels"], key=lambda k: k["display_order"])


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_program_argument(parser)
    arguments = parser.parse_args()
    print(" ".join(k["name"] for k in kernel_facts(resolve_program(parser, arguments))))
