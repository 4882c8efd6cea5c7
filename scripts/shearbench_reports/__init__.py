"""shearbench's Python reports: tables, plot data and comparisons made from what the
programs write (Google Benchmark JSON, rheology studies, LAMMPS comparisons).

Each report is a module run as `python3 -m shearbench_reports.NAME ...` with
scripts/ on PYTHONPATH (`PYTHONPATH=scripts`, as scripts/main-job.sh sets it);
`--help` on each gives its arguments. Shared by all: files.atomic_write (every
output file), provenance (revision, load average, CPU), programs (the shearbench
binary from --shearbench PATH or SHEARBENCH, never a guessed path), bench_stats
(statistics of benchmark repetitions) and suite_statistics (the suite's
blocking error, MSER cut and autocorrelation time, ported from C++).
"""
