#!/usr/bin/python3
"""shearbench_reports.files, the one atomic write of the reports: a new file gets
mode 0666 less the umask (0644 under umask 022, as open() gives; not mkstemp's
0600); no temporary is left beside it after a write that succeeded or after an
exception raised in the middle of one (the old file then stays as it was); an
existing file is replaced whole (a shorter text leaves no tail of the longer one,
and a reader that had the old file open still reads all of the old one); and the
text is written as given ("\\r\\n" of a csv writer stays). PYTHONPATH=scripts
(tests/CMakeLists.txt sets it)."""

import csv
import os
import stat
import tempfile

from shearbench_reports.files import atomic_open, atomic_write


class Interrupted(Exception):
    pass


def mode_of(path):
    return stat.S_IMODE(os.stat(path).st_mode)


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def main():
    checks = 0
    with tempfile.TemporaryDirectory() as folder:
        target = os.path.join(folder, "table.md")
        previous = os.umask(0o022)
        try:
            atomic_write(target, "first\n")
            check(mode_of(target) == 0o644, f"mode {oct(mode_of(target))} under umask 022, not 0o644")
            os.remove(target)
            for umask, expected in ((0o002, 0o664), (0o077, 0o600)):
                os.umask(umask)
                atomic_write(target, "first\n")
                check(mode_of(target) == expected, f"mode {oct(mode_of(target))} under umask {oct(umask)}")
                os.remove(target)
            os.umask(0o022)
        finally:
            os.umask(previous)
        checks += 1

        atomic_write(target, "a long first version\n" * 100)
        check(sorted(os.listdir(folder)) == ["table.md"], f"after a write: {sorted(os.listdir(folder))}")
        checks += 1

        # Replaced whole: a reader of the old file keeps it, the new one has nothing of it.
        with open(target) as reader:
            atomic_write(target, "short\n")
            check(reader.read() == "a long first version\n" * 100, "the old file changed under its reader")
        with open(target) as f:
            check(f.read() == "short\n", "the new file is not exactly the new text")
        checks += 1

        # An exception in the middle of a write: the old file stays, no temporary remains.
        try:
            with atomic_open(target) as out:
                out.write("half of a new ver")
                raise Interrupted()
        except Interrupted:
            pass
        else:
            raise AssertionError("the exception was swallowed")
        try:
            atomic_write(target, b"bytes, not text")  # fails inside the write
        except TypeError:
            pass
        else:
            raise AssertionError("atomic_write accepted bytes")
        with open(target) as f:
            check(f.read() == "short\n", "an interrupted write changed the file")
        check(sorted(os.listdir(folder)) == ["table.md"], f"after interrupted writes: {sorted(os.listdir(folder))}")
        checks += 1

        # As given: a csv writer's line ends, and UTF-8.
        with atomic_open(target) as out:
            csv.writer(out).writerow(["a", "± 1"])
        with open(target, "rb") as f:
            check(f.read() == "a,± 1\r\n".encode("utf-8"), "the csv row was not written as given")
        checks += 1

        # A relative path: the temporary goes beside it in the current folder.
        here = os.getcwd()
        os.chdir(folder)
        try:
            atomic_write("relative.csv", "x\n")
        finally:
            os.chdir(here)
        check(sorted(os.listdir(folder)) == ["relative.csv", "table.md"], f"relative: {sorted(os.listdir(folder))}")
        checks += 1
    print(f"atomic_write: {checks} checks passed")


if __name__ == "__main__":
    main()
