# The speed-versus-accuracy study from the CSVs of `shearbench accuracy`
# and shearbench_reports.accuracy_report. Usage (kernels: shearbench_reports.kernel_facts, the registry's display order):
#   gnuplot -e "dir='results'; kernels='oracle aos'" scripts/plot/accuracy.gp
# Each PNG is drawn to a temporary name and renamed, so a figure is never half-written.

set datafile separator comma
set terminal pngcairo size 960,680 enhanced font "DejaVu Sans,12"
set grid
set logscale xy
set format y "10^{%L}"
schemes = "exp-touch exp-event exp-step euler-touch euler-event euler-step"
# One scheme and precision of accuracy_by_step.csv; other rows become NaN (not drawn).
pick(scheme, precision, column) = (strcol(1) eq scheme && strcol(2) eq precision) ? column(column) : NaN

out = dir."/accuracy_convergence.png"
set output out.".tmp"
set title "Worst relative error of e over T_n/T_r in [0, 0.5] and random touch phases"
set xlabel "dt / T_n"
set ylabel "|e_{sim} / e - 1|, worst case"
set key bottom right box opaque
set xrange [0.002:0.12]
set yrange [1e-7:1]
plot for [k=1:words(schemes)] dir."/accuracy_by_step.csv" every ::1 using 3:(pick(word(schemes, k), "double", 4)) \
         with linespoints lw 2 pt 5+2*k title word(schemes, k)." (double)", \
     for [k=1:2] dir."/accuracy_by_step.csv" every ::1 using 3:(pick(word(schemes, k), "float", 4)) \
         with linespoints dt 2 lw 1.5 pt 4+2*k title word(schemes, k)." (float)", \
     0.5 * x with lines dt 3 lc rgb "gray40" title "slope 1", \
     0.5 * x * x with lines dt 4 lc rgb "gray20" title "slope 2"
set output
system("mv ".out.".tmp ".out)

# Error against cost, every choice (scheme x dt) of the kernels given, and their Pareto fronts.
on_kernel(kernel, column) = (strcol(1) eq kernel) ? column(column) : NaN
front(kernel, column) = (strcol(1) eq kernel && strcol(7) eq "1") ? column(column) : NaN
out = dir."/accuracy_pareto.png"
set output out.".tmp"
set title "Cost against accuracy: every scheme and dt (points), Pareto fronts (lines)"
set xlabel "cost: ns to advance one particle by one T_n (N = 10976, phi = 0.6, 1 thread)"
set ylabel "worst relative error of e"
set key top right box opaque
set xrange [*:*]
set yrange [1e-7:1]
plot for [k=1:words(kernels)] dir."/accuracy_pareto.csv" every ::1 using 6:(on_kernel(word(kernels, k), 5)) \
         with points pt 6+k ps 1 lc k notitle, \
     for [k=1:words(kernels)] dir."/accuracy_pareto.csv" every ::1 using 6:(front(word(kernels, k), 5)) \
         with linespoints lw 2 pt 5+k lc k title word(kernels, k)
set output
system("mv ".out.".tmp ".out)
