# Particle-steps per second against N for every kernel (full step, phi = 0.6),
# 1 and 2 threads, from results/benchmarks.csv (shearbench_reports.bench_report): the
# median of the repetitions, error bars from their min to their max, a line per
# kernel and thread count; the one-core target and the bound drawn across.
# The bound is measured in the same run: the fastest kernel's force-only
# evaluation (forces over a fixed neighbour list at fixed positions, no
# detection, no integration) on one thread, results/benchmarks_bound.csv.
# Usage: gnuplot -e "dir='results'; kernels='oracle aos'" scripts/plot/benchmarks.gp
set datafile separator comma
set terminal pngcairo size 1100,680 enhanced font "DejaVu Sans,12"
out = dir."/benchmarks.png"
set output out.".tmp"
set title "Full step (detection, forces, history, integration), phi = 0.6, sheared, double\n{/*0.8 median of the repetitions, bars min to max; date, git revision and load: results/benchmarks.md}"
set logscale xy
set xlabel "N (particles)"
set ylabel "particle-steps / s"
set format y "10^{%L}"
set grid
set key outside right
set xrange [50:300000]
# The one-core goal: the best kernel's full step at N = 10976 and 108000, phi = 0.6.
target = 4.0e7
full(kernel, threads) = strcol(1) eq "full_step" && strcol(2) eq kernel && abs($4 - 0.6) < 1e-9 && $5 == threads
pick(kernel, threads) = full(kernel, threads) ? $6 : NaN
bound(column) = abs($2 - 0.6) < 1e-9 ? column(column) : NaN
# The CSV lists each kernel's rows at one phi and thread count by N, so a line joins them.
# The bars first, so that the points of the lines are drawn over them.
plot for [k=1:words(kernels)] for [t=1:2] dir."/benchmarks.csv" using 3:(pick(word(kernels, k), t)):9:10 \
         with yerrorbars pt 0 lw 1 lc k notitle, \
     for [k=1:words(kernels)] dir."/benchmarks.csv" using 3:(pick(word(kernels, k), 1)) with linespoints lw 2 pt 7 lc k \
         title word(kernels, k)." 1 thread", \
     for [k=1:words(kernels)] dir."/benchmarks.csv" using 3:(pick(word(kernels, k), 2)) with linespoints lw 2 pt 5 dt 2 lc k \
         title word(kernels, k)." 2 threads", \
     dir."/benchmarks_bound.csv" using 1:(bound(4)) with linespoints lw 3 pt 9 ps 1.5 lc rgb "black" \
         title "bound: fastest force-only, 1 thread, same run", \
     dir."/benchmarks_bound.csv" using 1:(bound(4)):3 with labels offset 0,1.2 font ",9" notitle, \
     target with lines lw 2 lc rgb "red" dt 4 title "target, 1 core: 4.0e7"
set output
system("mv ".out.".tmp ".out)
