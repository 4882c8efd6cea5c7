# The paper's Fig. 12 from the tables of shearbench_reports.transition_report
# (fig12_C2_series.csv, fig12_levels.csv). Usage:
#   gnuplot -e "dir='results/rheology/transition'" scripts/plot/transition.gp
# One panel per shear rate: C2 = 2 a sigma_xz / (R gamma) against strain gamma t
# for each seed (block averages), with the lower- and upper-branch means drawn
# over the strain windows they are the means of. The PNG is drawn to a
# temporary name and renamed.

set datafile separator comma
set datafile columnheaders
series = dir."/fig12_C2_series.csv"
levels = dir."/fig12_levels.csv"
rates = system(sprintf("awk -F, 'NR > 1 {print $3}' %s | sort -g -u | tr '\\n' ' '", series))
seeds = system(sprintf("awk -F, 'NR > 1 {print $5}' %s | sort -g -u | tr '\\n' ' '", series))
phi = system(sprintf("awk -F, 'NR == 2 {printf \"%%s\", $2}' %s", series))
close(a, b) = abs(a - b) <= 1e-9 * abs(b)
at(g, s, name) = (close(column("shear_rate_Tn"), g) && column("seed") == s) ? column(name) : NaN

out = dir."/fig12_C2_series.png"
set terminal pngcairo size 1000, 300 * words(rates) + 80 enhanced font "DejaVu Sans,11"
set output out.".tmp"
set multiplot layout words(rates), 1 title sprintf("C_2 against strain at {/Symbol f} = %s (the paper's Fig. 12): lower branch, then the jump", phi)
set grid
set logscale y
set format y "%g"
set key top left box opaque
set ylabel "C_2 = 2 a {/Symbol s}_{xz} / (R {/Symbol g})"
do for [gi = 1:words(rates)] {
  g = real(word(rates, gi))
  set title sprintf("{/Symbol g} T_n = %s (%.3g per paper time unit 200 T_n)", word(rates, gi), 200 * g)
  if (gi == words(rates)) { set xlabel "strain {/Symbol g} t" } else { unset xlabel }
  plot for [si = 1:words(seeds)] series using "strain":(at(g, int(word(seeds, si)), "C2")) with lines lw 1 \
         lc si title sprintf("seed %s", word(seeds, si)), \
       for [si = 1:words(seeds)] levels using "strain_from":(at(g, int(word(seeds, si)), "C2")): \
         (column("strain_to") - column("strain_from")):(0) with vectors nohead lw 4 lc si dt 1 \
         title sprintf("seed %s: lower and upper branch means", word(seeds, si))
}
unset multiplot
set output
system("mv ".out.".tmp ".out)
