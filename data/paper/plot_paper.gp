# plot_paper.gp: the figures of the paper's Sec. 4 (J. Lee, arXiv cond-mat/9502028, Figs. 1-6)
# from the data `haff paper` writes: md as points with error bars (mean +- sem of its runs),
# the QI closure with the constants `haff fit` fitted to md at x <= 3 (solid black) and the
# kinetic closure with nothing fitted (dashed black), both averaged over md's bottom cell like
# for like where a figure shows bottom values.
# usage: gnuplot -e "dir='build/reproduce'" data/paper/plot_paper.gp
#
# Every series has its own legend entry. At N = 50 both closures depend on x = A f alone, so
# their lines at f = 20, 50 and 100 Hz coincide: each closure is drawn for every f in one style
# with one legend entry (a line per f would show if they ever parted). Axes cover the data
# (profiles: md's cells with at least 1% of the largest area fraction), not the theories' tails.
set grid
set key top left
fs = "20 50 100"
Ns = "50 100 150"
c(i) = i + 1
qi_title = "QI, constants fitted to md at x <= 3"
kin_title = "kinetic, nothing fitted"
# the title of closure line i of a set drawn for every f: the first only
once(i, t) = i == 0 ? t : ""
# the x axis of Figs. 1, 2, 5: md's x grid 0.5 ... 15 cm/s
set xrange [0.4:20]

# ---- Fig. 1: y_exp against x for f = 20, 50, 100 Hz (N = 50)
set terminal pngcairo size 760,560 font ",10" noenhanced
set output dir."/fig1.png"
set title "Fig. 1: expansion y_exp = y_cm(vibrated) - y_cm(at rest) against x = A f (N = 50)\nmd's solid piles (y_exp about 0: f = 20 Hz, x <= 1) lie below the axis"
set xlabel "x = A f (cm/s)"
set ylabel "y_exp (cm)"
set logscale xy
set format x "%g"
set format y "%g"
set yrange [0.01:30]
set key bottom right
plot for [i=0:2] dir."/fig1.dat" index i using 1:2:3 with yerrorbars pt 7 ps 0.7 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
     for [i=0:2] dir."/fig1.dat" index i using 1:4 with lines lw 2 lc rgb "black" title once(i, qi_title." (the same for every f)"), \
     for [i=0:2] dir."/fig1.dat" index i using 1:5 with lines lw 2 dt 2 lc rgb "black" title once(i, kin_title." (the same for every f)"), \
     0.1 * x**2 with lines lc rgb "gray50" dt 3 title "slope 2: y_exp ~ x^2 (QI, Eq. ts)", \
     0.1 * x**1.4 with lines lc rgb "gray50" dt 4 title "slope 1.4"
unset logscale
set yrange [*:*]

# ---- Fig. 2: rho(0) and sqrt T(0) against x
set terminal pngcairo size 1200,500 font ",10" noenhanced
set output dir."/fig2.png"
set multiplot layout 1,2 title "Fig. 2: md's bottom cell [0, 0.2 cm) against x (N = 50), the closures averaged over the same cell"
set title "(a) phi_cell0, its area fraction (the paper's rho(0))"
set ylabel "phi_cell0"
set logscale x
set yrange [0:*]
set key top right
plot for [i=0:2] dir."/fig2.dat" index i using 1:2:3 with yerrorbars pt 7 ps 0.7 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
     for [i=0:2] dir."/fig2.dat" index i using 1:6 with lines lw 2 lc rgb "black" title once(i, qi_title), \
     for [i=0:2] dir."/fig2.dat" index i using 1:7 with lines lw 2 dt 2 lc rgb "black" title once(i, kin_title)
set title "(b) sqrt T_cell0 (the paper's T(0)), md: lab frame, T pooled over samples (log axes)"
set ylabel "sqrt T_cell0 (cm/s)"
set logscale xy
# md's range (over the three f) with a margin
lo = 1e30
hi = 0
do for [i=0:2] {
  stats dir."/fig2.dat" index i using (sqrt($4)) nooutput
  lo = STATS_min < lo ? STATS_min : lo
  hi = STATS_max > hi ? STATS_max : hi
}
set yrange [lo / 1.4:hi * 1.4]
set key bottom right
plot for [i=0:2] dir."/fig2.dat" index i using 1:(sqrt($4)):($5/(2*sqrt($4))) with yerrorbars pt 7 ps 0.7 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
     for [i=0:2] dir."/fig2.dat" index i using 1:(sqrt($8)) with lines lw 2 lc rgb "black" title once(i, qi_title), \
     for [i=0:2] dir."/fig2.dat" index i using 1:(sqrt($9)) with lines lw 2 dt 2 lc rgb "black" title once(i, kin_title)
unset multiplot
unset logscale
set yrange [*:*]
set xrange [*:*]

# ---- the height axes of Figs. 3 and 4: up to md's highest cell holding at least 1% of its
# largest area fraction (over the three f), plus a margin
do for [xv in "3 10"] {
  t = 0
  do for [i=0:2] {
    stats dir."/fig34_x".xv.".dat" index i using 2 nooutput
    m = STATS_max
    stats dir."/fig34_x".xv.".dat" index i using ($2 >= 0.01 * m ? $1 : NaN) nooutput
    if (STATS_max > t) { t = STATS_max }
  }
  eval "ytop_x".xv." = ".sprintf("%.4g", t + 0.1 + 0.04 * t)
}
htop(xv) = xv eq "3" ? ytop_x3 : ytop_x10
# v where the height y is inside the axis, else NaN, so that the y axis is scaled on what is
# shown (an undefined x alone would not keep an error bar out of gnuplot's autoscaling)
hmax = 0
ifh(y, v) = y <= hmax ? v : NaN

# ---- Fig. 3: rho(y) at x = 3 and 10
set output dir."/fig3.png"
set multiplot layout 1,2 title "Fig. 3: area fraction phi(y) (the paper's rho(y)) at fixed x (N = 50); md: 0.2 cm cells at their centres, lab frame (y from the plate's mean position)"
set xlabel "y (cm); theory: from its wall"
set ylabel "area fraction phi(y) (the paper's rho)"
set yrange [0:*]
set key top right
do for [xv in "3 10"] {
  set title (xv eq "3" ? "(a)" : "(b)")." x = ".xv." cm/s"
  hmax = htop(xv)
  set xrange [-0.3:hmax]
  plot for [i=0:2] dir."/fig34_x".xv.".dat" index i using 1:(ifh($1, $2)):(ifh($1, $3)) with yerrorbars pt 7 ps 0.5 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
       for [i=0:2] dir."/fig34_theory_x".xv.".dat" index i+3 using 1:(ifh($1, $2)) with lines lw 2 lc rgb "black" title once(i, qi_title), \
       for [i=0:2] dir."/fig34_theory_x".xv.".dat" index i using 1:(ifh($1, $2)) with lines lw 2 dt 2 lc rgb "black" title once(i, kin_title)
}
unset multiplot

# ---- Fig. 4: sqrt T(y) at x = 3 and 10 (rows), md's per-snapshot T (Eq. defgrt) and its T
# pooled over samples (columns)
set terminal pngcairo size 1200,900 font ",10" noenhanced
set output dir."/fig4.png"
set multiplot layout 2,2 title "Fig. 4: sqrt T(y) at fixed x (N = 50); md: 0.2 cm cells at their centres, lab frame (y from the plate's mean position)"
set ylabel "sqrt T(y) (cm/s)"
set yrange [0:*]
panel = 0
do for [xv in "3 10"] {
  hmax = htop(xv)
  set xrange [-0.3:hmax]
  do for [col in "6 4"] {
    panel = panel + 1
    set title "(".substr("abcd", panel, panel).") x = ".xv." cm/s, ".(col eq "6" ? "md's per-snapshot T (Eq. defgrt)" : "md's T pooled over samples")
    k = col + 0
    # per-snapshot T falls with height, pooled T rises: the key where the data are not
    if (col eq "6") { set key top right } else { set key bottom right }
    plot for [i=0:2] dir."/fig34_x".xv.".dat" index i using 1:(ifh($1, sqrt(column(k)))):(ifh($1, column(k+1)/(2*sqrt(column(k))))) with yerrorbars pt 7 ps 0.5 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
         for [i=0:2] dir."/fig34_theory_x".xv.".dat" index i+3 using 1:(ifh($1, sqrt($3))) with lines lw 2 lc rgb "black" title once(i, qi_title), \
         for [i=0:2] dir."/fig34_theory_x".xv.".dat" index i using 1:(ifh($1, sqrt($3))) with lines lw 2 dt 2 lc rgb "black" title once(i, kin_title)
  }
}
unset multiplot
set xrange [*:*]
set yrange [*:*]

# ---- Fig. 5: scaled expansion for N = 50, 100, 150 (f = 100 Hz): md against each closure
set terminal pngcairo size 1200,500 font ",10" noenhanced
set output dir."/fig5.png"
set multiplot layout 1,2 title "Fig. 5: the scaled expansion y_exp N/50 against x (f = 100 Hz) for N = 50, 100, 150 (QI, Eq. ts: y_exp H independent of H)"
set xlabel "x = A f (cm/s)"
set ylabel "y_exp N / 50 (cm)"
set logscale xy
set xrange [0.4:20]
set yrange [0.01:30]
set key top left
set title "(a) md against QI, constants fitted to md at N = 50, x <= 3"
plot for [i=0:2] dir."/fig5.dat" index i using 1:2:3 with yerrorbars pt 7 ps 0.7 lc c(i) title "md N = ".word(Ns, i+1), \
     for [i=0:2] dir."/fig5.dat" index i using 1:4 with lines lw 2 lc c(i) title "QI N = ".word(Ns, i+1)
set title "(b) md against kinetic, nothing fitted"
plot for [i=0:2] dir."/fig5.dat" index i using 1:2:3 with yerrorbars pt 7 ps 0.7 lc c(i) title "md N = ".word(Ns, i+1), \
     for [i=0:2] dir."/fig5.dat" index i using 1:5 with lines lw 2 dt 2 lc c(i) title "kinetic N = ".word(Ns, i+1)
unset multiplot
unset logscale
set xrange [*:*]
set yrange [*:*]

# ---- Fig. 6: rho(0)^(-1/3) against x^2 over x <= 5, where the QI line is meant to hold
set terminal pngcairo size 760,560 font ",10" noenhanced
set output dir."/fig6.png"
x2max = 27
in6(x2, v) = x2 <= x2max ? v : NaN
set title "Fig. 6: phi_cell0^(-1/3) against x^2 (N = 50), a straight line for QI (Eq. tsy)\nmd's bottom cell (the paper's rho(0)); x <= 5 shown (x = 7, 10, 15 beyond the axis)"
set xlabel "x^2 (cm^2/s^2)"
set ylabel "phi_cell0^(-1/3)"
set xrange [0:x2max]
set key top left
plot for [i=0:2] dir."/fig6.dat" index i using 1:(in6($1, $2)):(in6($1, $3)) with yerrorbars pt 7 ps 0.7 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
     for [i=0:2] dir."/fig6.dat" index i using 1:(in6($1, $4)) with lines lw 2 lc rgb "black" title once(i, qi_title), \
     for [i=0:2] dir."/fig6.dat" index i using 1:(in6($1, $5)) with lines lw 2 dt 2 lc rgb "black" title once(i, kin_title)
