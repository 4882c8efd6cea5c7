"""The programs a report runs, named by the caller and never guessed.

A report that runs `shearbench` (or shearbench-lammps) takes its path from a
flag (--shearbench PATH) or, without the flag, from an environment variable
(SHEARBENCH); with neither it stops with status 2 and a message naming both,
rather than assuming a build folder such as build/release.
"""

import os

# (flag, environment variable, what it is, where a build puts it)
SHEARBENCH = ("--shearbench", "SHEARBENCH", "shearbench program", "suite/cli/shearbench of a build")
SHEARBENCH_LAMMPS = ("--shearbench-lammps", "SHEARBENCH_LAMMPS_DRIVER", "LAMMPS driver",
                     "suite/lammps/shearbench-lammps of a build with LAMMPS")


def _dest(flag):
    return flag.lstrip("-").replace("-", "_")


def add_program_argument(parser, program=SHEARBENCH):
    """Adds the program's flag to an argparse parser (unset by default)."""
    flag, variable, what, where = program
    parser.add_argument(flag, metavar="PATH", dest=_dest(flag),
                        help=f"the {what} ({where}); without it, the environment variable {variable}")


def resolve_program(parser, args, program=SHEARBENCH):
    """The program's path from the flag, else the environment; parser.error (status 2)
    when neither names one or the one named is not an executable file."""
    flag, variable, what, where = program
    given = getattr(args, _dest(flag))
    path = given or os.environ.get(variable, "")
    if not path:
        parser.error(f"no {what} given: pass {flag} PATH or set the environment variable {variable} ({where})")
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        parser.error(f"{flag if given else variable} = {path!r} is not an executable file ({where}: build it first)")
    return path
