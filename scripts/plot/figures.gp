# The paper's Figs. 1 and 2 (series model), the same for the parallel model, and
# the convergence of the simulated values with dt, from the CSVs that
# `shearbench figures` writes. Usage:
#   gnuplot -e "dir='results'; kernels='oracle aos'" scripts/plot/figures.gp
# Each PNG is drawn to a temporary name and renamed, so a figure is never half-written.

set datafile separator comma
set datafile missing "nan"
set terminal pngcairo size 900,640 enhanced font "DejaVu Sans,12"
set key top left box opaque
set grid
critical = 0.5423599607

sim = dir."/simulated_points.csv"
pt(k) = 5 + 2 * k
# Points of one kernel, model and step size; other rows become NaN (not drawn).
pick(kernel, model, dt, column) = (strcol(1) eq kernel && strcol(2) eq model && abs($3 - dt) < 1e-12) ? column(column) : NaN

define_plot(name) = sprintf("%s/%s.png", dir, name)

# Fig. 1: contact time.
out = define_plot("fig1_contact_time")
set output out.".tmp"
set title "Fig. 1: contact time of a head-on binary collision, series spring-dashpot"
set xlabel "T_n / T_r"
set ylabel "T_c / T_n"
set xrange [0:0.6]
set yrange [2:4]
set arrow 1 from critical, graph 0 to critical, graph 1 nohead dashtype 2 lc rgb "gray40"
set label 1 sprintf("critical %.6f: sticks beyond", critical) at critical, graph 0.93 right offset -0.5,0
plot dir."/analytic_series.csv" using 1:2 with lines lw 2 lc rgb "black" title "analytic", \
     for [k=1:words(kernels)] sim using 4:(pick(word(kernels, k), "series", 0.02, 6)) with points pt pt(k) ps 1.4 \
         title sprintf("%s, dt = T_n/50", word(kernels, k)), \
     for [k=1:words(kernels)] sim using 4:(pick(word(kernels, k), "series", 0.1, 6)) with points pt pt(k)+1 ps 1.4 \
         title sprintf("%s, dt = T_n/10", word(kernels, k))
set output
system("mv ".out.".tmp ".out)

# Fig. 2: restitution.
out = define_plot("fig2_restitution")
set output out.".tmp"
set title "Fig. 2: coefficient of restitution, series spring-dashpot"
set ylabel "e"
set yrange [0:1.05]
set key bottom left
set label 1 at critical, graph 0.93
plot dir."/analytic_series.csv" using 1:3 with lines lw 2 lc rgb "black" title "analytic", \
     for [k=1:words(kernels)] sim using 4:(pick(word(kernels, k), "series", 0.02, 8)) with points pt pt(k) ps 1.4 \
         title sprintf("%s, dt = T_n/50", word(kernels, k)), \
     for [k=1:words(kernels)] sim using 4:(pick(word(kernels, k), "series", 0.1, 8)) with points pt pt(k)+1 ps 1.4 \
         title sprintf("%s, dt = T_n/10", word(kernels, k))
set output
system("mv ".out.".tmp ".out)
unset arrow 1
unset label 1

# The parallel (Kelvin-Voigt) model: it rebounds only above T_n/T_r = 1/sqrt 2.
out = define_plot("parallel_model")
set output out.".tmp"
set terminal pngcairo size 1200,520 enhanced font "DejaVu Sans,12"
set output out.".tmp"
set multiplot layout 1,2 title "Parallel spring-dashpot (Kelvin-Voigt), head-on binary collision"
set xrange [0:4]
set xlabel "T_n / T_r = sqrt(mK)/R"
set key top right
set title "contact time"
set ylabel "T_c / T_n"
set yrange [2:6]
plot dir."/analytic_parallel.csv" using 1:2 with lines lw 2 lc rgb "black" title "analytic", \
     for [k=1:words(kernels)] sim using 4:(pick(word(kernels, k), "parallel", 0.02, 6)) with points pt pt(k) ps 1.4 \
         title sprintf("%s, dt = T_n/50", word(kernels, k))
set title "restitution"
set key bottom right
set ylabel "e"
set yrange [0:1]
plot dir."/analytic_parallel.csv" using 1:3 with lines lw 2 lc rgb "black" title "analytic", \
     for [k=1:words(kernels)] sim using 4:(pick(word(kernels, k), "parallel", 0.02, 8)) with points pt pt(k) ps 1.4 \
         title sprintf("%s, dt = T_n/50", word(kernels, k))
unset multiplot
set output
system("mv ".out.".tmp ".out)

# Convergence of the simulated values with dt (first kernel; the others are
# checked against it by the tests).
out = define_plot("convergence")
set terminal pngcairo size 1200,520 enhanced font "DejaVu Sans,12"
set output out.".tmp"
conv = dir."/convergence.csv"
set logscale xy
set format y "10^{%L}"
set xrange [0.004:0.1]
set yrange [1e-7:1]
set key top left
set xlabel "dt / T_n"
pickc(model, ratio, column) = (strcol(1) eq word(kernels, 1) && strcol(2) eq model && abs($3 - ratio) < 1e-9) ? abs(column(column)) : NaN
set multiplot layout 1,2 title sprintf("Binary collision, series model, kernel %s: relative error against the analytic value", word(kernels, 1))
set title "contact time T_c"
set ylabel "|relative error|"
plot for [r in "0 0.2 0.4 0.5"] conv using 4:(pickc("series", real(r), 5)) with linespoints title "T_n/T_r = ".r, \
     0.1 * x**2 with lines dashtype 2 lc rgb "gray40" title "slope 2"
set title "restitution e"
plot for [r in "0 0.2 0.4 0.5"] conv using 4:(pickc("series", real(r), 6)) with linespoints title "T_n/T_r = ".r, \
     0.5 * x with lines dashtype 2 lc rgb "gray40" title "slope 1"
unset multiplot
set output
system("mv ".out.".tmp ".out)
