# plot_paper.gp: the figures of the paper's Sec. 4 (J. Lee, arXiv cond-mat/9502028, Figs. 1-6)
# from the data `haff paper` writes: md as points with error bars (mean +- sem of its runs),
# the QI closure with the constants fitted by `haff fit` (lines) and the kinetic closure with
# nothing fitted (dashed), both averaged over md's bottom cell like for like.
# usage: gnuplot -e "dir='build/reproduce'" data/paper/plot_paper.gp
set terminal pngcairo size 1200,480 font ",10" noenhanced
set grid
set key top left
fs = "20 50 100"
c(i) = i + 1
# ---- Fig. 1: y_exp against x for f = 20, 50, 100 Hz (N = 50)
set terminal pngcairo size 700,520 font ",10" noenhanced
set output dir."/fig1.png"
set title "Fig. 1: expansion y_exp against x = A f (N = 50); lines: QI fitted, dashed: kinetic"
set xlabel "x = A f (cm/s)"
set ylabel "y_exp (cm)"
set logscale xy
set format y "%g"
set format x "%g"
set yrange [0.005:30]
set xrange [0.3:20]
# md's solid piles (y_exp <= 0, f = 20 Hz at x <= 1 where Gamma < 1) fall off the log axis
plot for [i=0:2] dir."/fig1.dat" index i using 1:2:3 with yerrorbars pt 7 ps 0.7 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
     for [i=0:2] dir."/fig1.dat" index i using 1:4 with lines lw 1.5 lc c(i) notitle, \
     for [i=0:2] dir."/fig1.dat" index i using 1:5 with lines lw 1.5 dt 2 lc c(i) notitle, \
     0.1 * x**2 with lines lc rgb "gray" dt 3 title "slope 2 (QI, Eq. ts)", \
     0.1 * x**1.4 with lines lc rgb "black" dt 4 title "slope 1.4"
unset format
set format y "%g"
set format x "%g"
set xrange [*:*]
set yrange [*:*]
unset logscale
# ---- Fig. 2: rho(0) and sqrt T(0) against x
set terminal pngcairo size 1200,480 font ",10" noenhanced
set output dir."/fig2.png"
set multiplot layout 1,2 title "Fig. 2: bottom cell [0, 0.2 cm) against x (N = 50); lines: QI fitted, dashed: kinetic"
set title "(a) area fraction rho(0)"
set ylabel "rho(0)"
set logscale x
set key top right
plot for [i=0:2] dir."/fig2.dat" index i using 1:2:3 with yerrorbars pt 7 ps 0.7 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
     for [i=0:2] dir."/fig2.dat" index i using 1:6 with lines lw 1.5 lc c(i) notitle, \
     for [i=0:2] dir."/fig2.dat" index i using 1:7 with lines lw 1.5 dt 2 lc c(i) notitle
set title "(b) sqrt T(0) (lab frame, pooled)"
set ylabel "sqrt T(0) (cm/s)"
set key top left
plot for [i=0:2] dir."/fig2.dat" index i using 1:(sqrt($4)):($5/(2*sqrt($4))) with yerrorbars pt 7 ps 0.7 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
     for [i=0:2] dir."/fig2.dat" index i using 1:(sqrt($8)) with lines lw 1.5 lc c(i) notitle, \
     for [i=0:2] dir."/fig2.dat" index i using 1:(sqrt($9)) with lines lw 1.5 dt 2 lc c(i) notitle
unset multiplot
unset logscale
# ---- Figs. 3 and 4: rho(y) and sqrt T(y) at x = 3 and 10
set output dir."/fig3.png"
set multiplot layout 1,2 title "Fig. 3: area fraction rho(y) at fixed x (N = 50); lines: QI fitted, dashed: kinetic"
set xlabel "y (cm)"
set ylabel "rho(y)"
set key top right
do for [xv in "3 10"] {
  set title "x = ".xv
  set xrange [0:(xv eq "3" ? 8 : 25)]
  plot for [i=0:2] dir."/fig34_x".xv.".dat" index i using 1:2:3 with yerrorbars pt 7 ps 0.5 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
       for [i=0:2] dir."/fig34_theory_x".xv.".dat" index i+3 using 1:2 with lines lw 1.5 lc c(i) notitle, \
       for [i=0:2] dir."/fig34_theory_x".xv.".dat" index i using 1:2 with lines lw 1.5 dt 2 lc c(i) notitle
}
unset multiplot
set output dir."/fig4.png"
set multiplot layout 1,2 title "Fig. 4: sqrt T(y) at fixed x (N = 50; md: per-snapshot T, Eq. defgrt, and pooled T open); lines: QI fitted, dashed: kinetic"
set ylabel "sqrt T(y) (cm/s)"
do for [xv in "3 10"] {
  set title "x = ".xv
  set xrange [0:(xv eq "3" ? 8 : 25)]
  plot for [i=0:2] dir."/fig34_x".xv.".dat" index i using 1:(sqrt($6)):($7/(2*sqrt($6))) with yerrorbars pt 7 ps 0.5 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
       for [i=0:2] dir."/fig34_x".xv.".dat" index i using 1:(sqrt($4)) with points pt 6 ps 0.5 lc c(i) notitle, \
       for [i=0:2] dir."/fig34_theory_x".xv.".dat" index i+3 using 1:(sqrt($3)) with lines lw 1.5 lc c(i) notitle, \
       for [i=0:2] dir."/fig34_theory_x".xv.".dat" index i using 1:(sqrt($3)) with lines lw 1.5 dt 2 lc c(i) notitle
}
unset multiplot
set xrange [*:*]
# ---- Fig. 5: scaled expansion for N = 50, 100, 150 (f = 100 Hz)
set terminal pngcairo size 700,520 font ",10" noenhanced
set output dir."/fig5.png"
set yrange [0.01:30]
set title "Fig. 5: y_exp N/50 against x (f = 100 Hz); QI: y_exp H independent of H (Eq. ts)"
set xlabel "x = A f (cm/s)"
set ylabel "y_exp N / 50 (cm)"
set logscale xy
set key top left
Ns = "50 100 150"
plot for [i=0:2] dir."/fig5.dat" index i using 1:2:3 with yerrorbars pt 7 ps 0.7 lc c(i) title "md N = ".word(Ns, i+1), \
     for [i=0:2] dir."/fig5.dat" index i using 1:4 with lines lw 1.5 lc c(i) notitle, \
     for [i=0:2] dir."/fig5.dat" index i using 1:5 with lines lw 1.5 dt 2 lc c(i) notitle
unset logscale
set yrange [*:*]
# ---- Fig. 6: rho(0)^(-1/3) against x^2
set output dir."/fig6.png"
set title "Fig. 6: rho(0)^(-1/3) against x^2 (N = 50): straight for QI (Eq. tsy)"
set xlabel "x^2 (cm^2/s^2)"
set ylabel "rho(0)^(-1/3)"
set xrange [0:30]
plot for [i=0:2] dir."/fig6.dat" index i using 1:2:3 with yerrorbars pt 7 ps 0.7 lc c(i) title "md f = ".word(fs, i+1)." Hz", \
     for [i=0:2] dir."/fig6.dat" index i using 1:4 with lines lw 1.5 lc c(i) notitle, \
     for [i=0:2] dir."/fig6.dat" index i using 1:5 with lines lw 1.5 dt 2 lc c(i) notitle
