# gnuplot script of `haff asymptotics --plot FILE.png`: |relative error| of every approximation
# of I0(z) against z, log-log. haff runs it and writes the PNG (read from gnuplot's standard
# output) atomically:
#   gnuplot -e "dat='DATA'; nterms=N; zmin=Z0; zmax=Z1" haff/plot_asymptotics.gp > FILE.png
# DATA: whitespace-separated rows z, |err| of paper, large1..largeN, small1..smallN ('NaN' where
# the error is zero or not finite: such points are left out on log axes).
set terminal pngcairo size 1100,680 font ",10" noenhanced
set datafile missing "NaN"
set logscale xy
set xrange [zmin:zmax]
# 1e-17: below double rounding (1.1e-16); 10: errors beyond that are off the scale
set yrange [1e-17:10]
set format x "%.0e"
set format y "%.0e"
set xlabel "z, the argument of I0 (dimensionless; z = (H - y)/l in the paper's T(y))"
set ylabel "|approximation/exact - 1| (dimensionless)"
set title "I0(z): the paper's e^z/sqrt(2 pi z) (Eq. (asymi)) and the truncated series against GSL's exact I0"
set grid xtics ytics mxtics mytics lc rgb "#dddddd"
set key outside right top box spacing 1.1
set samples 2
# one colour per number of terms n, the same n the same colour in both series (solid: large z,
# dashed: small z), spread over a palette so that no two n share one for any N
set palette defined (0 "#6a3d9a", 0.25 "#1f78b4", 0.5 "#33a02c", 0.75 "#ff7f00", 1 "#e31a1c")
unset colorbox
frac(k) = nterms > 1 ? (k - 1.0) / (nterms - 1) : 0
# the tolerances of the ranges (1e-2, 1e-4, 1e-8), one legend entry for the three
plot 1e-2 with lines dt 3 lc rgb "#777777" title "tolerances 1e-2, 1e-4, 1e-8", \
     1e-4 with lines dt 3 lc rgb "#777777" notitle, \
     1e-8 with lines dt 3 lc rgb "#777777" notitle, \
     dat using 1:2 every 4 with points pt 6 ps 1.2 lc rgb "black" title "paper e^z/sqrt(2 pi z), Eq. (asymi)", \
     for [k=1:nterms] dat using 1:(column(2 + k)) with lines lw 2 dt 1 lc palette frac frac(k) \
         title sprintf("large-z series, n = %d (A&S 9.7.1)", k), \
     for [k=1:nterms] dat using 1:(column(2 + nterms + k)) with lines lw 2 dt 2 lc palette frac frac(k) \
         title sprintf("small-z series, n = %d (A&S 9.6.10)", k)
