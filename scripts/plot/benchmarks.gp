# Particle-steps per second against N for every kernel (full step, phi = 0.6),
# 1 and 2 threads, from results/benchmarks.csv (scripts/bench_report.py).
# Usage: gnuplot -e "dir='results'; kernels='oracle aos'" scripts/plot/benchmarks.gp
set datafile separator comma
set terminal pngcairo size 1000,640 enhanced font "DejaVu Sans,12"
out = dir."/benchmarks.png"
set output out.".tmp"
set title "Full step (detection, forces, history, integration), phi = 0.6, sheared, double"
set logscale xy
set xlabel "N (particles)"
set ylabel "particle-steps / s"
set format y "10^{%L}"
set grid
set key outside right
set xrange [50:300000]
pick(kernel, threads) = (strcol(1) eq "full_step" && strcol(2) eq kernel && abs($4 - 0.6) < 1e-9 && $5 == threads) ? $6 : NaN
plot for [k=1:words(kernels)] dir."/benchmarks.csv" using 3:(pick(word(kernels, k), 1)) with linespoints lw 2 pt 7 lc k \
         title word(kernels, k)." 1 thread", \
     for [k=1:words(kernels)] dir."/benchmarks.csv" using 3:(pick(word(kernels, k), 2)) with linespoints lw 2 pt 5 dt 2 lc k \
         title word(kernels, k)." 2 threads", \
     2.5e7 with lines lc rgb "gray40" dt 3 title "target, 1 core"
set output
system("mv ".out.".tmp ".out)
