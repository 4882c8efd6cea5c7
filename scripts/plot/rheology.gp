# The rheology study's figures from the tables `shearbench rheology` writes
# (points.csv, kinetic_theory.csv, and a point's series.csv). Usage:
#   gnuplot -e "dir='results/rheology/paper'" scripts/plot/rheology.gp
#   gnuplot -e "dir='...'; point='phi0.521-e0.8-g0.00075-s1'" scripts/plot/rheology.gp   (adds the C2 time series)
# Stresses are dimensionless as P / (rho_p d^2 gamma^2), P compression positive
# (reference/PHYSICS.md, sections 7 and 9). Each PNG is drawn to a temporary name
# and renamed.

set datafile separator comma
set datafile columnheaders
set terminal pngcairo size 1000,700 enhanced font "DejaVu Sans,12"
set grid
set key top left box opaque

points = dir."/points.csv"
theory = dir."/kinetic_theory.csv"
# The study's shear rates and restitutions, from the table itself.
rates = system(sprintf("awk -F, 'NR > 1 {print $5}' %s | sort -g -u | tr '\\n' ' '", points))
restitutions = system(sprintf("awk -F, 'NR > 1 {print $3}' %s | sort -g -r -u | tr '\\n' ' '", points))
fractions = system(sprintf("awk -F, 'NR > 1 {print $2}' %s | sort -g -u | tr '\\n' ' '", points))
close(a, b) = abs(a - b) <= 1e-9 * abs(b)
# A column of the rows with restitution e and shear rate g; other rows NaN.
at(e, g, name) = (close(column("restitution"), e) && close(column("shear_rate_Tn"), g)) ? column(name) : NaN
theory_at(form, e, name) = (strcol("radial_distribution") eq form && close(column("restitution"), e)) ? column(name) : NaN
png(name) = sprintf("%s/%s.png", dir, name)
# The contact model, from the copy of the study file that the study keeps.
model = system(sprintf("sed -n 's/^model *= *\"\\(.*\\)\".*/\\1/p' %s/study.toml", dir))
if (model eq "") model = "series"

do for [ei = 1:words(restitutions)] {
  e = real(word(restitutions, ei))
  # Figs. 3-6 and 7-10 of the paper: each stress against phi, total, with the theory.
  do for [quantity in "P_xx P_yy P_zz tau"] {
    name = quantity eq "tau" ? "tau_dimensionless" : quantity."_dimensionless"
    label = quantity eq "tau" ? "{/Symbol s}_{xz}" : sprintf("P_{%s}", substr(quantity, 3, 4))
    out = png(sprintf("stress_%s_e%s", quantity, word(restitutions, ei)))
    set output out.".tmp"
    set title sprintf("%s / ({/Symbol r}_p d^2 {/Symbol g}^2) against volume fraction, e = %g (%s model)", label, e, model)
    set xlabel "volume fraction {/Symbol f}"
    set ylabel sprintf("%s / ({/Symbol r}_p d^2 {/Symbol g}^2)", label)
    set logscale y
    set xrange [0.2:0.72]
    theory_column = quantity eq "tau" ? "tau_dimensionless" : "P_dimensionless"
    plot theory using "phi":(theory_at("carnahan-starling", e, theory_column)) with lines lw 2 lc rgb "black" \
           title "kinetic theory (Lun et al. 1984), Carnahan-Starling g_0", \
         theory using "phi":(theory_at("lun-savage", e, theory_column)) with lines lw 2 dt 2 lc rgb "black" \
           title "same, Lun-Savage g_0", \
         for [gi = 1:words(rates)] points using "phi":(at(e, real(word(rates, gi)), name)) \
           with linespoints pt 5 + gi title sprintf("{/Symbol g} T_n = %s", word(rates, gi))
    set output
    system("mv ".out.".tmp ".out)
  }
  # Collisional and streaming parts of the pressure and the shear stress.
  out = png(sprintf("stress_parts_e%s", word(restitutions, ei)))
  set output out.".tmp"
  set title sprintf("collisional and streaming parts, e = %g, lowest shear rate", e)
  set ylabel "stress / ({/Symbol r}_p d^2 {/Symbol g}^2)"
  g = real(word(rates, 1))
  plot theory using "phi":(theory_at("carnahan-starling", e, "P_collisional")) with lines lw 2 lc rgb "dark-red" \
         title "p collisional, theory", \
       theory using "phi":(theory_at("carnahan-starling", e, "P_streaming")) with lines lw 2 lc rgb "dark-blue" \
         title "p streaming, theory", \
       theory using "phi":(theory_at("carnahan-starling", e, "tau_collisional")) with lines lw 2 dt 2 lc rgb "dark-red" \
         title "{/Symbol s}_{xz} collisional, theory", \
       theory using "phi":(theory_at("carnahan-starling", e, "tau_streaming")) with lines lw 2 dt 2 lc rgb "dark-blue" \
         title "{/Symbol s}_{xz} streaming, theory", \
       points using "phi":(at(e, g, "P_collisional_dimensionless")) with points pt 7 lc rgb "dark-red" title "p collisional", \
       points using "phi":(at(e, g, "P_streaming_dimensionless")) with points pt 7 lc rgb "dark-blue" title "p streaming", \
       points using "phi":(at(e, g, "tau_collisional_dimensionless")) with points pt 6 lc rgb "dark-red" \
         title "{/Symbol s}_{xz} collisional", \
       points using "phi":(at(e, g, "tau_streaming_dimensionless")) with points pt 6 lc rgb "dark-blue" \
         title "{/Symbol s}_{xz} streaming"
  set output
  system("mv ".out.".tmp ".out)
  unset logscale y

  # Fig. 11: C2 against the shear rate, one line per volume fraction.
  out = png(sprintf("C2_against_shear_rate_e%s", word(restitutions, ei)))
  set output out.".tmp"
  set title sprintf("effective viscosity C_2 = 2 a {/Symbol s}_{xz} / (R {/Symbol g}) against shear rate, e = %g", e)
  set xlabel "{/Symbol g} T_n"
  set ylabel "C_2"
  set autoscale x
  set logscale y
  set key outside right
  fraction_at(phi, name) = (close(column("restitution"), e) && close(column("phi"), phi)) ? column(name) : NaN
  plot for [fi = 1:words(fractions)] points using "shear_rate_Tn":(fraction_at(real(word(fractions, fi)), "C2")): \
         (fraction_at(real(word(fractions, fi)), "C2_se")) with yerrorlines pt 5 + fi \
         title sprintf("{/Symbol f} = %s", word(fractions, fi))
  set output
  system("mv ".out.".tmp ".out)
  unset logscale y
  set key top left

  # The stress ratio sigma_xz / p against phi (the paper puts the parallel
  # model's between 0.1 and 1: the two dashed lines), with its standard error.
  out = png(sprintf("stress_ratio_e%s", word(restitutions, ei)))
  set output out.".tmp"
  set title sprintf("stress ratio {/Symbol s}_{xz} / p against volume fraction, e = %g (%s model)", e, model)
  set xlabel "volume fraction {/Symbol f}"
  set ylabel "{/Symbol s}_{xz} / p"
  set key inside top right
  set xrange [0.2:0.72]
  set yrange [0:*]
  plot 0.1 with lines dt 2 lc rgb "gray40" notitle, 1.0 with lines dt 2 lc rgb "gray40" notitle, \
       for [gi = 1:words(rates)] points using "phi":(at(e, real(word(rates, gi)), "stress_ratio")): \
         (at(e, real(word(rates, gi)), "mu_se")) with yerrorlines pt 5 + gi \
         title sprintf("{/Symbol g} T_n = %s", word(rates, gi))
  set output
  system("mv ".out.".tmp ".out)
  set autoscale y
  set key top left
}

# Fig. 12: the time series of C2 of one point.
if (exists("point")) {
  # The point's stress series: stress_series.csv (format 2), or the series.csv
  # of a point written before it (format 1); both have strain and C2.
  series = sprintf("%s/%s/stress_series.csv", dir, point)
  if (system(sprintf("test -f '%s' && echo 1 || echo 0", series)) eq "0") {
    series = sprintf("%s/%s/series.csv", dir, point)
  }
  out = png(sprintf("C2_series_%s", point))
  set output out.".tmp"
  set title sprintf("C_2 = 2 a {/Symbol s}_{xz} / (R {/Symbol g}) against strain, %s", point)
  set xlabel "strain {/Symbol g} t"
  set ylabel "C_2"
  set autoscale
  unset logscale
  plot series using "strain":"C2" with lines lc rgb "gray70" title "per sample", \
       series using "strain":"C2" smooth bezier with lines lw 2 lc rgb "black" title "smoothed (Bezier)"
  set output
  system("mv ".out.".tmp ".out)
}
